#include "phri/model/abg_filter.h"

namespace phri {

void AbgFilter::Update(double z) noexcept {
  if (!initialised_) {
    x_ = z;
    v_ = a_ = 0.0;
    initialised_ = true;
    return;
  }
  const double x_pred = x_ + dt_ * v_ + 0.5 * dt_ * dt_ * a_;
  const double v_pred = v_ + dt_ * a_;
  const double r = z - x_pred;
  x_ = x_pred + gains_.alpha * r;
  v_ = v_pred + gains_.beta / dt_ * r;
  a_ = a_ + 2.0 * gains_.gamma / (dt_ * dt_) * r;
}

}  // namespace phri
