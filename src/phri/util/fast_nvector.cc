#include "phri/util/fast_nvector.h"

#include <nvector/nvector_serial.h>

#include <cmath>

namespace phri {

namespace {

using Real = realtype;

inline sunindextype Size(N_Vector v) { return NV_LENGTH_S(v); }
inline Real* Data(N_Vector v) { return NV_DATA_S(v); }

// --- elementwise building blocks (each one case of the serial kernels) -----------------------

// y ← a x + y, with the a = ±1 shortcuts.
void Axpy(Real a, const Real* x, Real* y, sunindextype n) {
  if (a == 1.0) {
    for (sunindextype i = 0; i < n; ++i) y[i] += x[i];
  } else if (a == -1.0) {
    for (sunindextype i = 0; i < n; ++i) y[i] -= x[i];
  } else {
    for (sunindextype i = 0; i < n; ++i) y[i] += a * x[i];
  }
}

// z ← a x + b y for one triple of arrays, choosing the same special case as SUNDIALS.
void LinearSumArrays(Real a, const Real* x, Real b, const Real* y, Real* z, sunindextype n,
                     bool z_is_x, bool z_is_y) {
  if (b == 1.0 && z_is_y) return Axpy(a, x, z, n);
  if (a == 1.0 && z_is_x) return Axpy(b, y, z, n);
  if (a == 1.0 && b == 1.0) {
    for (sunindextype i = 0; i < n; ++i) z[i] = x[i] + y[i];
  } else if (a == 1.0 && b == -1.0) {
    for (sunindextype i = 0; i < n; ++i) z[i] = x[i] - y[i];
  } else if (a == -1.0 && b == 1.0) {
    for (sunindextype i = 0; i < n; ++i) z[i] = y[i] - x[i];
  } else if (a == 1.0) {
    for (sunindextype i = 0; i < n; ++i) z[i] = (b * y[i]) + x[i];
  } else if (b == 1.0) {
    for (sunindextype i = 0; i < n; ++i) z[i] = (a * x[i]) + y[i];
  } else if (a == -1.0) {
    for (sunindextype i = 0; i < n; ++i) z[i] = (b * y[i]) - x[i];
  } else if (b == -1.0) {
    for (sunindextype i = 0; i < n; ++i) z[i] = (a * x[i]) - y[i];
  } else if (a == b) {
    for (sunindextype i = 0; i < n; ++i) z[i] = a * (x[i] + y[i]);
  } else if (a == -b) {
    for (sunindextype i = 0; i < n; ++i) z[i] = a * (x[i] - y[i]);
  } else {
    for (sunindextype i = 0; i < n; ++i) z[i] = (a * x[i]) + (b * y[i]);
  }
}

Real WeightedSquareSum(const Real* x, const Real* w, sunindextype n) {
  Real sum = 0.0;
  for (sunindextype i = 0; i < n; ++i) {
    const Real p = x[i] * w[i];
    sum += p * p;
  }
  return sum;
}

Real WeightedSquareSumMask(const Real* x, const Real* w, const Real* id, sunindextype n) {
  Real sum = 0.0;
  for (sunindextype i = 0; i < n; ++i) {
    if (id[i] > 0.0) {
      const Real p = x[i] * w[i];
      sum += p * p;
    }
  }
  return sum;
}

// --- standard operations ---------------------------------------------------------------------

void LinearSum(Real a, N_Vector x, Real b, N_Vector y, N_Vector z) {
  LinearSumArrays(a, Data(x), b, Data(y), Data(z), Size(x), z == x, z == y);
}

void Const(Real c, N_Vector z) {
  Real* zd = Data(z);
  for (sunindextype i = 0, n = Size(z); i < n; ++i) zd[i] = c;
}

void Prod(N_Vector x, N_Vector y, N_Vector z) {
  const Real *xd = Data(x), *yd = Data(y);
  Real* zd = Data(z);
  for (sunindextype i = 0, n = Size(x); i < n; ++i) zd[i] = xd[i] * yd[i];
}

void Div(N_Vector x, N_Vector y, N_Vector z) {
  const Real *xd = Data(x), *yd = Data(y);
  Real* zd = Data(z);
  for (sunindextype i = 0, n = Size(x); i < n; ++i) zd[i] = xd[i] / yd[i];
}

void ScaleArrays(Real c, const Real* x, Real* z, sunindextype n, bool in_place) {
  if (in_place) {
    for (sunindextype i = 0; i < n; ++i) z[i] *= c;
  } else if (c == 1.0) {
    for (sunindextype i = 0; i < n; ++i) z[i] = x[i];
  } else if (c == -1.0) {
    for (sunindextype i = 0; i < n; ++i) z[i] = -x[i];
  } else {
    for (sunindextype i = 0; i < n; ++i) z[i] = c * x[i];
  }
}

void Scale(Real c, N_Vector x, N_Vector z) { ScaleArrays(c, Data(x), Data(z), Size(x), z == x); }

void Abs(N_Vector x, N_Vector z) {
  const Real* xd = Data(x);
  Real* zd = Data(z);
  for (sunindextype i = 0, n = Size(x); i < n; ++i) zd[i] = std::abs(xd[i]);
}

void Inv(N_Vector x, N_Vector z) {
  const Real* xd = Data(x);
  Real* zd = Data(z);
  for (sunindextype i = 0, n = Size(x); i < n; ++i) zd[i] = 1.0 / xd[i];
}

void AddConst(N_Vector x, Real b, N_Vector z) {
  const Real* xd = Data(x);
  Real* zd = Data(z);
  for (sunindextype i = 0, n = Size(x); i < n; ++i) zd[i] = xd[i] + b;
}

Real DotProd(N_Vector x, N_Vector y) {
  const Real *xd = Data(x), *yd = Data(y);
  Real sum = 0.0;
  for (sunindextype i = 0, n = Size(x); i < n; ++i) sum += xd[i] * yd[i];
  return sum;
}

Real MaxNorm(N_Vector x) {
  const Real* xd = Data(x);
  Real max = 0.0;
  for (sunindextype i = 0, n = Size(x); i < n; ++i) {
    if (std::abs(xd[i]) > max) max = std::abs(xd[i]);
  }
  return max;
}

Real WSqrSumLocal(N_Vector x, N_Vector w) { return WeightedSquareSum(Data(x), Data(w), Size(x)); }

Real WSqrSumMaskLocal(N_Vector x, N_Vector w, N_Vector id) {
  return WeightedSquareSumMask(Data(x), Data(w), Data(id), Size(x));
}

Real WrmsNorm(N_Vector x, N_Vector w) {
  return std::sqrt(WeightedSquareSum(Data(x), Data(w), Size(x)) / Size(x));
}

Real WrmsNormMask(N_Vector x, N_Vector w, N_Vector id) {
  return std::sqrt(WeightedSquareSumMask(Data(x), Data(w), Data(id), Size(x)) / Size(x));
}

Real Min(N_Vector x) {
  const Real* xd = Data(x);
  Real min = xd[0];
  for (sunindextype i = 1, n = Size(x); i < n; ++i) {
    if (xd[i] < min) min = xd[i];
  }
  return min;
}

Real WL2Norm(N_Vector x, N_Vector w) {
  return std::sqrt(WeightedSquareSum(Data(x), Data(w), Size(x)));
}

Real L1Norm(N_Vector x) {
  const Real* xd = Data(x);
  Real sum = 0.0;
  for (sunindextype i = 0, n = Size(x); i < n; ++i) sum += std::abs(xd[i]);
  return sum;
}

void Compare(Real c, N_Vector x, N_Vector z) {
  const Real* xd = Data(x);
  Real* zd = Data(z);
  for (sunindextype i = 0, n = Size(x); i < n; ++i) zd[i] = std::abs(xd[i]) >= c ? 1.0 : 0.0;
}

booleantype InvTest(N_Vector x, N_Vector z) {
  const Real* xd = Data(x);
  Real* zd = Data(z);
  booleantype no_zero = SUNTRUE;
  for (sunindextype i = 0, n = Size(x); i < n; ++i) {
    if (xd[i] == 0.0) {
      no_zero = SUNFALSE;
    } else {
      zd[i] = 1.0 / xd[i];
    }
  }
  return no_zero;
}

booleantype ConstrMask(N_Vector c, N_Vector x, N_Vector m) {
  const Real *cd = Data(c), *xd = Data(x);
  Real* md = Data(m);
  bool violated = false;
  for (sunindextype i = 0, n = Size(x); i < n; ++i) {
    md[i] = 0.0;
    if (cd[i] == 0.0) continue;
    if ((std::abs(cd[i]) > 1.5 && xd[i] * cd[i] <= 0.0) ||
        (std::abs(cd[i]) > 0.5 && xd[i] * cd[i] < 0.0)) {
      md[i] = 1.0;
      violated = true;
    }
  }
  return violated ? SUNFALSE : SUNTRUE;
}

Real MinQuotient(N_Vector num, N_Vector denom) {
  const Real *nd = Data(num), *dd = Data(denom);
  bool first = true;
  Real min = BIG_REAL;
  for (sunindextype i = 0, n = Size(num); i < n; ++i) {
    if (dd[i] == 0.0) continue;
    const Real q = nd[i] / dd[i];
    if (first) {
      min = q;
      first = false;
    } else {
      min = min < q ? min : q;  // SUNMIN, including its NaN behaviour
    }
  }
  return min;
}

// --- fused operations ------------------------------------------------------------------------

// z ← Σ c_i X_i over arrays, with SUNDIALS' in-place cases.
void LinearCombinationArrays(int nvec, const Real* c, Real* const* x, Real* z, sunindextype n) {
  if (x[0] == z && c[0] == 1.0) {
    for (int i = 1; i < nvec; ++i) {
      for (sunindextype j = 0; j < n; ++j) z[j] += c[i] * x[i][j];
    }
    return;
  }
  if (x[0] == z) {
    for (sunindextype j = 0; j < n; ++j) z[j] *= c[0];
  } else {
    for (sunindextype j = 0; j < n; ++j) z[j] = c[0] * x[0][j];
  }
  for (int i = 1; i < nvec; ++i) {
    for (sunindextype j = 0; j < n; ++j) z[j] += c[i] * x[i][j];
  }
}

constexpr int kMaxStackVectors = 64;  // CVODES uses at most q_max + 1 = 13 at once

int LinearCombination(int nvec, Real* c, N_Vector* X, N_Vector z) {
  if (nvec < 1) return -1;
  if (nvec == 1) {
    Scale(c[0], X[0], z);
    return 0;
  }
  if (nvec == 2) {
    LinearSum(c[0], X[0], c[1], X[1], z);
    return 0;
  }
  if (nvec > kMaxStackVectors) return -1;
  Real* x[kMaxStackVectors];
  for (int i = 0; i < nvec; ++i) x[i] = Data(X[i]);
  LinearCombinationArrays(nvec, c, x, Data(z), Size(z));
  return 0;
}

int ScaleAddMulti(int nvec, Real* a, N_Vector x, N_Vector* Y, N_Vector* Z) {
  if (nvec < 1) return -1;
  if (nvec == 1) {
    LinearSum(a[0], x, 1.0, Y[0], Z[0]);
    return 0;
  }
  const Real* xd = Data(x);
  const sunindextype n = Size(x);
  for (int i = 0; i < nvec; ++i) {
    Real* yd = Data(Y[i]);
    if (Y == Z) {
      for (sunindextype j = 0; j < n; ++j) yd[j] += a[i] * xd[j];
    } else {
      Real* zd = Data(Z[i]);
      for (sunindextype j = 0; j < n; ++j) zd[j] = a[i] * xd[j] + yd[j];
    }
  }
  return 0;
}

int DotProdMulti(int nvec, N_Vector x, N_Vector* Y, Real* dots) {
  if (nvec < 1) return -1;
  if (nvec == 1) {
    dots[0] = DotProd(x, Y[0]);
    return 0;
  }
  const Real* xd = Data(x);
  const sunindextype n = Size(x);
  for (int i = 0; i < nvec; ++i) {
    const Real* yd = Data(Y[i]);
    dots[i] = 0.0;
    for (sunindextype j = 0; j < n; ++j) dots[i] += xd[j] * yd[j];
  }
  return 0;
}

// --- vector array operations -----------------------------------------------------------------

int LinearSumVectorArray(int nvec, Real a, N_Vector* X, Real b, N_Vector* Y, N_Vector* Z) {
  if (nvec < 1) return -1;
  if (nvec == 1) {
    LinearSum(a, X[0], b, Y[0], Z[0]);
    return 0;
  }
  // The array kernels test aliasing of the whole arrays (Z == Y, Z == X), not of the vectors.
  const bool z_is_y = Z == Y, z_is_x = Z == X;
  const sunindextype n = Size(Z[0]);
  for (int i = 0; i < nvec; ++i) {
    LinearSumArrays(a, Data(X[i]), b, Data(Y[i]), Data(Z[i]), n, z_is_x, z_is_y);
  }
  return 0;
}

int ScaleVectorArray(int nvec, Real* c, N_Vector* X, N_Vector* Z) {
  if (nvec < 1) return -1;
  if (nvec == 1) {
    Scale(c[0], X[0], Z[0]);
    return 0;
  }
  const sunindextype n = Size(Z[0]);
  for (int i = 0; i < nvec; ++i) {
    Real* zd = Data(Z[i]);
    if (X == Z) {
      for (sunindextype j = 0; j < n; ++j) zd[j] *= c[i];
    } else {
      const Real* xd = Data(X[i]);
      for (sunindextype j = 0; j < n; ++j) zd[j] = c[i] * xd[j];
    }
  }
  return 0;
}

int ConstVectorArray(int nvec, Real c, N_Vector* Z) {
  if (nvec < 1) return -1;
  for (int i = 0; i < nvec; ++i) Const(c, Z[i]);
  return 0;
}

int WrmsNormVectorArray(int nvec, N_Vector* X, N_Vector* W, Real* norms) {
  if (nvec < 1) return -1;
  const sunindextype n = Size(X[0]);
  for (int i = 0; i < nvec; ++i) {
    norms[i] = std::sqrt(WeightedSquareSum(Data(X[i]), Data(W[i]), n) / n);
  }
  return 0;
}

int WrmsNormMaskVectorArray(int nvec, N_Vector* X, N_Vector* W, N_Vector id, Real* norms) {
  if (nvec < 1) return -1;
  const sunindextype n = Size(X[0]);
  for (int i = 0; i < nvec; ++i) {
    norms[i] = std::sqrt(WeightedSquareSumMask(Data(X[i]), Data(W[i]), Data(id), n) / n);
  }
  return 0;
}

int ScaleAddMultiVectorArray(int nvec, int nsum, Real* a, N_Vector* X, N_Vector** Y, N_Vector** Z) {
  if (nvec < 1 || nsum < 1) return -1;
  if (nvec == 1) {
    if (nsum == 1) {
      LinearSum(a[0], X[0], 1.0, Y[0][0], Z[0][0]);
      return 0;
    }
    // SUNDIALS gathers Y[j][0], Z[j][0] into fresh arrays, so its in-place test never holds:
    // Z = a x + Y elementwise (equal to Y += a x when the vectors coincide).
    const Real* xd = Data(X[0]);
    const sunindextype n = Size(X[0]);
    for (int j = 0; j < nsum; ++j) {
      const Real* yd = Data(Y[j][0]);
      Real* zd = Data(Z[j][0]);
      for (sunindextype k = 0; k < n; ++k) zd[k] = a[j] * xd[k] + yd[k];
    }
    return 0;
  }
  if (nsum == 1) return LinearSumVectorArray(nvec, a[0], X, 1.0, Y[0], Z[0]);
  const sunindextype n = Size(X[0]);
  for (int i = 0; i < nvec; ++i) {
    const Real* xd = Data(X[i]);
    for (int j = 0; j < nsum; ++j) {
      Real* yd = Data(Y[j][i]);
      if (Y == Z) {
        for (sunindextype k = 0; k < n; ++k) yd[k] += a[j] * xd[k];
      } else {
        Real* zd = Data(Z[j][i]);
        for (sunindextype k = 0; k < n; ++k) zd[k] = a[j] * xd[k] + yd[k];
      }
    }
  }
  return 0;
}

int LinearCombinationVectorArray(int nvec, int nsum, Real* c, N_Vector** X, N_Vector* Z) {
  if (nvec < 1 || nsum < 1) return -1;
  if (nsum > kMaxStackVectors) return -1;
  if (nvec == 1) {
    if (nsum == 1) {
      Scale(c[0], X[0][0], Z[0]);
      return 0;
    }
    if (nsum == 2) {
      LinearSum(c[0], X[0][0], c[1], X[1][0], Z[0]);
      return 0;
    }
    Real* x[kMaxStackVectors];
    for (int i = 0; i < nsum; ++i) x[i] = Data(X[i][0]);
    LinearCombinationArrays(nsum, c, x, Data(Z[0]), Size(Z[0]));
    return 0;
  }
  if (nsum == 1) {
    // SUNDIALS scales with c[0] through ScaleVectorArray (in place when X[0] == Z).
    const sunindextype n = Size(Z[0]);
    for (int j = 0; j < nvec; ++j) {
      Real* zd = Data(Z[j]);
      if (X[0] == Z) {
        for (sunindextype k = 0; k < n; ++k) zd[k] *= c[0];
      } else {
        const Real* xd = Data(X[0][j]);
        for (sunindextype k = 0; k < n; ++k) zd[k] = c[0] * xd[k];
      }
    }
    return 0;
  }
  if (nsum == 2) return LinearSumVectorArray(nvec, c[0], X[0], c[1], X[1], Z);
  const sunindextype n = Size(Z[0]);
  const bool in_place = X[0] == Z;
  for (int j = 0; j < nvec; ++j) {
    Real* zd = Data(Z[j]);
    if (in_place && c[0] == 1.0) {
      // z += Σ_{i ≥ 1} c_i X_i
    } else if (in_place) {
      for (sunindextype k = 0; k < n; ++k) zd[k] *= c[0];
    } else {
      const Real* xd = Data(X[0][j]);
      for (sunindextype k = 0; k < n; ++k) zd[k] = c[0] * xd[k];
    }
    for (int i = 1; i < nsum; ++i) {
      const Real* xd = Data(X[i][j]);
      for (sunindextype k = 0; k < n; ++k) zd[k] += c[i] * xd[k];
    }
  }
  return 0;
}

}  // namespace

bool UseOptimizedSerialKernels(N_Vector v) {
  if (v == nullptr || v->ops == nullptr || N_VGetVectorID(v) != SUNDIALS_NVEC_SERIAL) {
    return false;
  }
  N_Vector_Ops ops = v->ops;
  ops->nvlinearsum = LinearSum;
  ops->nvconst = Const;
  ops->nvprod = Prod;
  ops->nvdiv = Div;
  ops->nvscale = Scale;
  ops->nvabs = Abs;
  ops->nvinv = Inv;
  ops->nvaddconst = AddConst;
  ops->nvdotprod = DotProd;
  ops->nvmaxnorm = MaxNorm;
  ops->nvwrmsnorm = WrmsNorm;
  ops->nvwrmsnormmask = WrmsNormMask;
  ops->nvmin = Min;
  ops->nvwl2norm = WL2Norm;
  ops->nvl1norm = L1Norm;
  ops->nvcompare = Compare;
  ops->nvinvtest = InvTest;
  ops->nvconstrmask = ConstrMask;
  ops->nvminquotient = MinQuotient;
  ops->nvlinearcombination = LinearCombination;
  ops->nvscaleaddmulti = ScaleAddMulti;
  ops->nvdotprodmulti = DotProdMulti;
  ops->nvlinearsumvectorarray = LinearSumVectorArray;
  ops->nvscalevectorarray = ScaleVectorArray;
  ops->nvconstvectorarray = ConstVectorArray;
  ops->nvwrmsnormvectorarray = WrmsNormVectorArray;
  ops->nvwrmsnormmaskvectorarray = WrmsNormMaskVectorArray;
  ops->nvscaleaddmultivectorarray = ScaleAddMultiVectorArray;
  ops->nvlinearcombinationvectorarray = LinearCombinationVectorArray;
  ops->nvdotprodlocal = DotProd;
  ops->nvmaxnormlocal = MaxNorm;
  ops->nvminlocal = Min;
  ops->nvl1normlocal = L1Norm;
  ops->nvinvtestlocal = InvTest;
  ops->nvconstrmasklocal = ConstrMask;
  ops->nvminquotientlocal = MinQuotient;
  ops->nvwsqrsumlocal = WSqrSumLocal;
  ops->nvwsqrsummasklocal = WSqrSumMaskLocal;
  ops->nvdotprodmultilocal = DotProdMulti;
  return true;
}

}  // namespace phri
