// The optimised serial kernels give bit-identical results to SUNDIALS' own serial kernels, case by
// case (special scalars, aliasing), and CVODES runs with them.
#include "phri/util/fast_nvector.h"

#include <gtest/gtest.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>

#include <cstring>
#include <functional>
#include <vector>

#include "phri/sim/random.h"

namespace phri {
namespace {

constexpr int kLength = 11;
constexpr int kVectors = 14;

class FastNVectorTest : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_EQ(SUNContext_Create(nullptr, &context_), 0);
    for (int set = 0; set < 2; ++set) {
      for (int i = 0; i < kVectors; ++i) {
        v_[set][i] = N_VNew_Serial(kLength, context_);
        N_VEnableFusedOps_Serial(v_[set][i], SUNTRUE);
      }
    }
    for (int i = 0; i < kVectors; ++i) ASSERT_TRUE(UseOptimizedSerialKernels(v_[1][i]));
  }
  void TearDown() override {
    for (auto& set : v_) {
      for (N_Vector v : set) N_VDestroy(v);
    }
    SUNContext_Free(&context_);
  }

  // Fills both sets with the same random data (some exact zeros, for the masks and tests).
  void Fill(std::uint64_t seed) {
    Random rng(seed);
    for (int i = 0; i < kVectors; ++i) {
      for (int j = 0; j < kLength; ++j) {
        const double x = (j + i) % 7 == 3 ? 0.0 : 4.0 * rng.Uniform() - 2.0;
        NV_Ith_S(v_[0][i], j) = x;
        NV_Ith_S(v_[1][i], j) = x;
      }
    }
  }

  // Runs `op` on both sets (set 0 through SUNDIALS' kernels, set 1 through ours) and compares every
  // vector bit for bit, and the returned values.
  void Check(const char* what, const std::function<double(N_Vector*)>& op, std::uint64_t seed) {
    Fill(seed);
    const double r0 = op(v_[0]);
    const double r1 = op(v_[1]);
    EXPECT_EQ(std::memcmp(&r0, &r1, sizeof r0), 0) << what << ": " << r0 << " vs " << r1;
    for (int i = 0; i < kVectors; ++i) {
      EXPECT_EQ(std::memcmp(NV_DATA_S(v_[0][i]), NV_DATA_S(v_[1][i]), kLength * sizeof(double)), 0)
          << what << ", vector " << i;
    }
  }

  SUNContext context_ = nullptr;
  N_Vector v_[2][kVectors] = {};
};

TEST_F(FastNVectorTest, KernelsInstalledOnlyOnSerialVectors) {
  EXPECT_FALSE(UseOptimizedSerialKernels(nullptr));
  // Clones inherit the table (CVODES clones its work vectors from the template).
  N_Vector clone = N_VClone(v_[1][0]);
  EXPECT_EQ(clone->ops->nvlinearsum, v_[1][0]->ops->nvlinearsum);
  EXPECT_NE(clone->ops->nvlinearsum, v_[0][0]->ops->nvlinearsum);
  N_VDestroy(clone);
}

TEST_F(FastNVectorTest, StandardOperationsAreBitIdentical) {
  const double scalars[] = {1.0, -1.0, 0.3, -0.7, 2.5};
  std::uint64_t seed = 1;
  for (double a : scalars) {
    for (double b : {1.0, -1.0, a, -a, 0.45}) {
      // Every aliasing pattern of z with x and y.
      for (int alias = 0; alias < 3; ++alias) {
        Check(
            "LinearSum",
            [&](N_Vector* v) {
              N_Vector z = alias == 0 ? v[2] : (alias == 1 ? v[0] : v[1]);
              N_VLinearSum(a, v[0], b, v[1], z);
              return 0.0;
            },
            seed++);
      }
    }
    for (int alias = 0; alias < 2; ++alias) {
      Check(
          "Scale",
          [&](N_Vector* v) {
            N_VScale(a, v[0], alias ? v[0] : v[1]);
            return 0.0;
          },
          seed++);
    }
    Check(
        "Const",
        [&](N_Vector* v) {
          N_VConst(a, v[0]);
          return 0.0;
        },
        seed++);
    Check(
        "AddConst",
        [&](N_Vector* v) {
          N_VAddConst(v[0], a, v[1]);
          return 0.0;
        },
        seed++);
    Check(
        "Compare",
        [&](N_Vector* v) {
          N_VCompare(std::abs(a) / 2, v[0], v[1]);
          return 0.0;
        },
        seed++);
  }
  Check(
      "Prod",
      [](N_Vector* v) {
        N_VProd(v[0], v[1], v[2]);
        return 0.0;
      },
      seed++);
  Check(
      "Div",
      [](N_Vector* v) {
        N_VDiv(v[0], v[1], v[2]);
        return 0.0;
      },
      seed++);
  Check(
      "Abs",
      [](N_Vector* v) {
        N_VAbs(v[0], v[1]);
        return 0.0;
      },
      seed++);
  Check(
      "Inv",
      [](N_Vector* v) {
        N_VInv(v[0], v[1]);
        return 0.0;
      },
      seed++);
  Check(
      "DotProd", [](N_Vector* v) { return N_VDotProd(v[0], v[1]); }, seed++);
  Check(
      "MaxNorm", [](N_Vector* v) { return N_VMaxNorm(v[0]); }, seed++);
  Check(
      "WrmsNorm", [](N_Vector* v) { return N_VWrmsNorm(v[0], v[1]); }, seed++);
  Check(
      "WrmsNormMask", [](N_Vector* v) { return N_VWrmsNormMask(v[0], v[1], v[2]); }, seed++);
  Check(
      "Min", [](N_Vector* v) { return N_VMin(v[0]); }, seed++);
  Check(
      "WL2Norm", [](N_Vector* v) { return N_VWL2Norm(v[0], v[1]); }, seed++);
  Check(
      "L1Norm", [](N_Vector* v) { return N_VL1Norm(v[0]); }, seed++);
  Check(
      "InvTest", [](N_Vector* v) { return double(N_VInvTest(v[0], v[1])); }, seed++);
  Check(
      "ConstrMask", [](N_Vector* v) { return double(N_VConstrMask(v[0], v[1], v[2])); }, seed++);
  Check(
      "MinQuotient", [](N_Vector* v) { return N_VMinQuotient(v[0], v[1]); }, seed++);
  Check(
      "WSqrSumLocal", [](N_Vector* v) { return N_VWSqrSumLocal(v[0], v[1]); }, seed++);
  Check(
      "WSqrSumMaskLocal", [](N_Vector* v) { return N_VWSqrSumMaskLocal(v[0], v[1], v[2]); },
      seed++);
}

TEST_F(FastNVectorTest, FusedAndArrayOperationsAreBitIdentical) {
  std::uint64_t seed = 1000;
  for (int n = 1; n <= 4; ++n) {
    for (double c0 : {1.0, -1.0, 0.6}) {
      double c[4] = {c0, 0.25, -1.5, 1.0};
      for (int in_place = 0; in_place < 2; ++in_place) {
        Check(
            "LinearCombination",
            [&](N_Vector* v) {
              N_VLinearCombination(n, c, v, in_place ? v[0] : v[5]);
              return 0.0;
            },
            seed++);
        Check(
            "ScaleAddMulti",
            [&](N_Vector* v) {
              N_VScaleAddMulti(n, c, v[5], v, in_place ? v : v + 1);
              return 0.0;
            },
            seed++);
        Check(
            "ScaleVectorArray",
            [&](N_Vector* v) {
              N_VScaleVectorArray(n, c, v, in_place ? v : v + 2);
              return 0.0;
            },
            seed++);
        for (double b : {1.0, -1.0, c0, -c0, 0.3}) {
          Check(
              "LinearSumVectorArray",
              [&](N_Vector* v) {
                N_VLinearSumVectorArray(n, c0, v, b, v + 2, in_place ? v + 2 : v + 1);
                return 0.0;
              },
              seed++);
        }
      }
      Check(
          "DotProdMulti",
          [&](N_Vector* v) {
            double dots[4] = {};
            N_VDotProdMulti(n, v[5], v, dots);
            return dots[0] + 3.0 * dots[n - 1];
          },
          seed++);
      Check(
          "WrmsNormVectorArray",
          [&](N_Vector* v) {
            double norms[4] = {};
            N_VWrmsNormVectorArray(n, v, v + 1, norms);
            return norms[0] * 7.0 + norms[n - 1];
          },
          seed++);
      Check(
          "WrmsNormMaskVectorArray",
          [&](N_Vector* v) {
            double norms[4] = {};
            N_VWrmsNormMaskVectorArray(n, v, v + 1, v[5], norms);
            return norms[0] * 7.0 + norms[n - 1];
          },
          seed++);
      Check(
          "ConstVectorArray",
          [&](N_Vector* v) {
            N_VConstVectorArray(n, c0, v);
            return 0.0;
          },
          seed++);
    }
  }
  // Two-level arrays: nvec × nsum.
  for (int nvec = 1; nvec <= 2; ++nvec) {
    for (int nsum = 1; nsum <= 3; ++nsum) {
      for (int in_place = 0; in_place < 2; ++in_place) {
        double c[3] = {in_place ? 1.0 : 0.7, -0.4, 1.3};
        Check(
            "LinearCombinationVectorArray",
            [&](N_Vector* v) {
              N_Vector* x[3] = {v, v + 2, v + 4};
              N_VLinearCombinationVectorArray(nvec, nsum, c, x, in_place ? v : v + 4);
              return 0.0;
            },
            seed++);
        Check(
            "ScaleAddMultiVectorArray",
            [&](N_Vector* v) {
              N_Vector* y[3] = {v, v + 1, v + 2};
              N_Vector* z[3] = {v + 3, v + 4, v + 5};
              N_VScaleAddMultiVectorArray(nvec, nsum, c, v + 4, y, in_place ? y : z);
              return 0.0;
            },
            seed++);
      }
    }
  }
}

}  // namespace
}  // namespace phri
