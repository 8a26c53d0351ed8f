#include "fast_serial_kernels.hpp"

#include <nvector/nvector_serial.h>
#include <sunmatrix/sunmatrix_band.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "loop_hints.hpp"  // SEGMIX_IVDEP, SEGMIX_MULTIVERSION

namespace segmix::numerics::detail {

namespace {

inline double* data(N_Vector v) { return NV_DATA_S(v); }
inline sunindextype length(N_Vector v) { return NV_LENGTH_S(v); }

SEGMIX_MULTIVERSION void linear_sum(sunrealtype a, N_Vector x, sunrealtype b, N_Vector y,
                                    N_Vector z) {
  const double *xd = data(x), *yd = data(y);
  double* zd = data(z);
  const auto n = length(z);
  SEGMIX_IVDEP
  for (sunindextype i = 0; i < n; ++i) zd[i] = a * xd[i] + b * yd[i];
}
void constant(sunrealtype c, N_Vector z) { std::fill_n(data(z), length(z), c); }
void product(N_Vector x, N_Vector y, N_Vector z) {
  const double *xd = data(x), *yd = data(y);
  double* zd = data(z);
  SEGMIX_IVDEP
  for (sunindextype i = 0, n = length(z); i < n; ++i) zd[i] = xd[i] * yd[i];
}
void divide(N_Vector x, N_Vector y, N_Vector z) {
  const double *xd = data(x), *yd = data(y);
  double* zd = data(z);
  SEGMIX_IVDEP
  for (sunindextype i = 0, n = length(z); i < n; ++i) zd[i] = xd[i] / yd[i];
}
SEGMIX_MULTIVERSION void scale(sunrealtype c, N_Vector x, N_Vector z) {
  const double* xd = data(x);
  double* zd = data(z);
  SEGMIX_IVDEP
  for (sunindextype i = 0, n = length(z); i < n; ++i) zd[i] = c * xd[i];
}
void absolute(N_Vector x, N_Vector z) {
  const double* xd = data(x);
  double* zd = data(z);
  SEGMIX_IVDEP
  for (sunindextype i = 0, n = length(z); i < n; ++i) zd[i] = std::fabs(xd[i]);
}
void inverse(N_Vector x, N_Vector z) {
  const double* xd = data(x);
  double* zd = data(z);
  SEGMIX_IVDEP
  for (sunindextype i = 0, n = length(z); i < n; ++i) zd[i] = 1.0 / xd[i];
}
void add_constant(N_Vector x, sunrealtype b, N_Vector z) {
  const double* xd = data(x);
  double* zd = data(z);
  SEGMIX_IVDEP
  for (sunindextype i = 0, n = length(z); i < n; ++i) zd[i] = xd[i] + b;
}
sunrealtype dot(N_Vector x, N_Vector y) {
  const double *xd = data(x), *yd = data(y);
  double s = 0.0;
  for (sunindextype i = 0, n = length(x); i < n; ++i) s += xd[i] * yd[i];
  return s;
}
sunrealtype max_norm(N_Vector x) {
  const double* xd = data(x);
  double m = 0.0;
  for (sunindextype i = 0, n = length(x); i < n; ++i) m = std::max(m, std::fabs(xd[i]));
  return m;
}
SEGMIX_MULTIVERSION sunrealtype wsqrsum(N_Vector x, N_Vector w) {
  const double *xd = data(x), *wd = data(w);
  double s = 0.0;
  for (sunindextype i = 0, n = length(x); i < n; ++i) {
    const double p = xd[i] * wd[i];
    s += p * p;
  }
  return s;
}
sunrealtype wrms_norm(N_Vector x, N_Vector w) {
  return std::sqrt(wsqrsum(x, w) / static_cast<double>(length(x)));
}
sunrealtype minimum(N_Vector x) {
  const double* xd = data(x);
  double m = xd[0];
  for (sunindextype i = 1, n = length(x); i < n; ++i) m = std::min(m, xd[i]);
  return m;
}
void compare(sunrealtype c, N_Vector x, N_Vector z) {
  const double* xd = data(x);
  double* zd = data(z);
  SEGMIX_IVDEP
  for (sunindextype i = 0, n = length(z); i < n; ++i) zd[i] = std::fabs(xd[i]) >= c ? 1.0 : 0.0;
}
booleantype inv_test(N_Vector x, N_Vector z) {
  const double* xd = data(x);
  double* zd = data(z);
  bool ok = true;
  for (sunindextype i = 0, n = length(z); i < n; ++i) {
    if (xd[i] == 0.0) {
      ok = false;
    } else {
      zd[i] = 1.0 / xd[i];
    }
  }
  return ok ? SUNTRUE : SUNFALSE;
}
// z = sum_k c_k X_k; z may alias X_0, which is safe element by element.
SEGMIX_MULTIVERSION int linear_combination(int nv, sunrealtype* c, N_Vector* X, N_Vector z) {
  double* zd = data(z);
  const auto n = length(z);
  const double* x0 = data(X[0]);
  SEGMIX_IVDEP
  for (sunindextype i = 0; i < n; ++i) zd[i] = c[0] * x0[i];
  for (int k = 1; k < nv; ++k) {
    const double* xk = data(X[k]);
    const double ck = c[k];
    SEGMIX_IVDEP
    for (sunindextype i = 0; i < n; ++i) zd[i] += ck * xk[i];
  }
  return 0;
}
// Z_k = a_k x + Y_k.
SEGMIX_MULTIVERSION int scale_add_multi(int nv, sunrealtype* a, N_Vector x, N_Vector* Y,
                                        N_Vector* Z) {
  const double* xd = data(x);
  const auto n = length(x);
  for (int k = 0; k < nv; ++k) {
    const double* yd = data(Y[k]);
    double* zd = data(Z[k]);
    const double ak = a[k];
    SEGMIX_IVDEP
    for (sunindextype i = 0; i < n; ++i) zd[i] = ak * xd[i] + yd[i];
  }
  return 0;
}

// ---- band-matrix operations ---------------------------------------------------------------
// CVLS copies, zeroes and shifts the Jacobian (SUNMatCopy, SUNMatZero, SUNMatScaleAddI) at every
// linear-solver setup; the library's versions are unoptimised like its vector kernels.

bool same_shape(SUNMatrix A, SUNMatrix B) {
  return SM_COLUMNS_B(A) == SM_COLUMNS_B(B) && SM_UBAND_B(A) == SM_UBAND_B(B) &&
         SM_LBAND_B(A) == SM_LBAND_B(B) && SM_SUBAND_B(A) == SM_SUBAND_B(B);
}
int band_zero(SUNMatrix A) {
  std::fill_n(SM_DATA_B(A), SM_LDATA_B(A), 0.0);
  return 0;
}
int band_copy(SUNMatrix A, SUNMatrix B) {               // B = A
  if (!same_shape(A, B)) return SUNMatCopy_Band(A, B);  // the library handles reshaping
  std::copy_n(SM_DATA_B(A), SM_LDATA_B(A), SM_DATA_B(B));
  return 0;
}
int band_scale_add_identity(sunrealtype c, SUNMatrix A) {  // A = c A + I
  double* d = SM_DATA_B(A);
  const auto n = SM_LDATA_B(A);
  for (sunindextype i = 0; i < n; ++i) d[i] *= c;
  for (sunindextype j = 0; j < SM_COLUMNS_B(A); ++j) SM_ELEMENT_B(A, j, j) += 1.0;
  return 0;
}
SUNMatrix band_clone(SUNMatrix A) {  // clones (CVLS's saved Jacobian) get the same fast ops
  SUNMatrix B = SUNBandMatrixStorage(SM_COLUMNS_B(A), SM_UBAND_B(A), SM_LBAND_B(A), SM_SUBAND_B(A),
                                     A->sunctx);
  if (B) install_fast_band_ops(B);
  return B;
}

// ---- tridiagonal direct solver --------------------------------------------------------------

struct TridiagonalContent {
  std::vector<double> lower, diag, upper;  // factors: L unit lower (lower), U (diag, upper)
  long last_flag = 0;
};

TridiagonalContent& content(SUNLinearSolver S) {
  return *static_cast<TridiagonalContent*>(S->content);
}

SUNLinearSolver_Type tri_type(SUNLinearSolver) { return SUNLINEARSOLVER_DIRECT; }
SUNLinearSolver_ID tri_id(SUNLinearSolver) { return SUNLINEARSOLVER_CUSTOM; }
int tri_initialize(SUNLinearSolver) { return SUNLS_SUCCESS; }

int tri_setup(SUNLinearSolver S, SUNMatrix A) {
  auto& f = content(S);
  const auto n = static_cast<std::size_t>(SM_COLUMNS_B(A));
  f.lower.resize(n);
  f.diag.resize(n);
  f.upper.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const auto ii = static_cast<sunindextype>(i);
    f.diag[i] = SM_ELEMENT_B(A, ii, ii);
    f.lower[i] = i > 0 ? SM_ELEMENT_B(A, ii, ii - 1) : 0.0;
    f.upper[i] = i + 1 < n ? SM_ELEMENT_B(A, ii, ii + 1) : 0.0;
  }
  // Doolittle LU of a tridiagonal matrix: l_i = a_i / u_{i-1}, u_i = d_i - l_i c_{i-1}.
  for (std::size_t i = 0; i < n; ++i) {
    if (i > 0) {
      f.lower[i] /= f.diag[i - 1];
      f.diag[i] -= f.lower[i] * f.upper[i - 1];
    }
    if (f.diag[i] == 0.0) {
      f.last_flag = static_cast<long>(i + 1);
      return static_cast<int>(i + 1);  // recoverable: CVODE retries with a smaller step
    }
  }
  f.last_flag = 0;
  return SUNLS_SUCCESS;
}

int tri_solve(SUNLinearSolver S, SUNMatrix, N_Vector x, N_Vector b, sunrealtype) {
  const auto& f = content(S);
  const std::size_t n = f.diag.size();
  double* xd = data(x);
  const double* bd = data(b);
  if (xd != bd) std::copy(bd, bd + n, xd);
  for (std::size_t i = 1; i < n; ++i) xd[i] -= f.lower[i] * xd[i - 1];
  xd[n - 1] /= f.diag[n - 1];
  for (std::size_t i = n - 1; i-- > 0;) xd[i] = (xd[i] - f.upper[i] * xd[i + 1]) / f.diag[i];
  return SUNLS_SUCCESS;
}

sunindextype tri_last_flag(SUNLinearSolver S) { return content(S).last_flag; }

int tri_free(SUNLinearSolver S) {
  if (!S) return SUNLS_SUCCESS;
  // The C API stores our content as void*; ownership is ours from make_tridiagonal_solver.
  delete static_cast<TridiagonalContent*>(S->content);  // NOLINT(cppcoreguidelines-owning-memory)
  S->content = nullptr;
  SUNLinSolFreeEmpty(S);
  return SUNLS_SUCCESS;
}

}  // namespace

void install_fast_serial_ops(N_Vector v) {
  auto* ops = v->ops;
  ops->nvlinearsum = linear_sum;
  ops->nvconst = constant;
  ops->nvprod = product;
  ops->nvdiv = divide;
  ops->nvscale = scale;
  ops->nvabs = absolute;
  ops->nvinv = inverse;
  ops->nvaddconst = add_constant;
  ops->nvdotprod = dot;
  ops->nvmaxnorm = max_norm;
  ops->nvwrmsnorm = wrms_norm;
  ops->nvwsqrsumlocal = wsqrsum;
  ops->nvmin = minimum;
  ops->nvminlocal = minimum;
  ops->nvmaxnormlocal = max_norm;
  ops->nvdotprodlocal = dot;
  ops->nvcompare = compare;
  ops->nvinvtest = inv_test;
  ops->nvinvtestlocal = inv_test;
  ops->nvlinearcombination = linear_combination;
  ops->nvscaleaddmulti = scale_add_multi;
}

void install_fast_band_ops(SUNMatrix A) {
  A->ops->zero = band_zero;
  A->ops->copy = band_copy;
  A->ops->scaleaddi = band_scale_add_identity;
  A->ops->clone = band_clone;
}

SUNLinearSolver make_tridiagonal_solver(N_Vector, SUNContext ctx) {
  SUNLinearSolver S = SUNLinSolNewEmpty(ctx);
  if (!S) return nullptr;
  S->ops->gettype = tri_type;
  S->ops->getid = tri_id;
  S->ops->initialize = tri_initialize;
  S->ops->setup = tri_setup;
  S->ops->solve = tri_solve;
  S->ops->lastflag = tri_last_flag;
  S->ops->free = tri_free;
  S->content =
      new TridiagonalContent();  // NOLINT(cppcoreguidelines-owning-memory): freed in tri_free
  return S;
}

}  // namespace segmix::numerics::detail
