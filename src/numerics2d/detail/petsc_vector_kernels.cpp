#include "petsc_vector_kernels.hpp"

#include <nvector/nvector_petsc.h>

#include <cmath>
#include <cstdio>
#include <exception>
#include <type_traits>

#include "../../numerics/detail/loop_hints.hpp"  // SEGMIX_IVDEP, SEGMIX_MULTIVERSION

namespace segmix::numerics2d::detail {

namespace {

// The ops are C callbacks returning values, not error codes: an exception must not cross the
// SUNDIALS frames. Getting the array of a VECSEQ/VECMPI only fails on a corrupted object.
void must(PetscErrorCode ierr, const char* call) {
  if (ierr == 0) return;
  std::fprintf(stderr, "segmix: PETSc %s failed (error %d) in a vector kernel\n", call,
               static_cast<int>(ierr));
  std::terminate();
}

// View of a vector's local array for the scope of a kernel: read-only, or writable (which bumps
// the Vec's state, so that PETSc's cached norms are invalidated).
template <bool Writable>
class LocalArray {
 public:
  using Pointer = std::conditional_t<Writable, PetscScalar*, const PetscScalar*>;
  explicit LocalArray(N_Vector v) : vec_(N_VGetVector_Petsc(v)) {
    if constexpr (Writable) {
      must(VecGetArray(vec_, &data_), "VecGetArray");
    } else {
      must(VecGetArrayRead(vec_, &data_), "VecGetArrayRead");
    }
  }
  ~LocalArray() {
    if constexpr (Writable) {
      VecRestoreArray(vec_, &data_);
    } else {
      VecRestoreArrayRead(vec_, &data_);
    }
  }
  LocalArray(const LocalArray&) = delete;
  LocalArray& operator=(const LocalArray&) = delete;
  Pointer data() const { return data_; }

 private:
  Vec vec_;
  Pointer data_ = nullptr;
};
using ReadArray = LocalArray<false>;
using WriteArray = LocalArray<true>;

PetscInt local_length(N_Vector v) {
  PetscInt n = 0;
  must(VecGetLocalSize(N_VGetVector_Petsc(v), &n), "VecGetLocalSize");
  return n;
}

// sum_i f(i) over i < n with four partial sums, so that the loop vectorises without
// -ffast-math (the order of summation changes the result at round-off only).
template <typename Term>
inline double sum4(PetscInt n, Term f) {
  double s[4] = {0.0, 0.0, 0.0, 0.0};
  PetscInt i = 0;
  for (; i + 4 <= n; i += 4) {
    for (int k = 0; k < 4; ++k) s[k] += f(i + k);
  }
  for (; i < n; ++i) s[0] += f(i);
  return (s[0] + s[1]) + (s[2] + s[3]);
}

// sum_i (x_i w_i)^2 over the local part.
SEGMIX_MULTIVERSION double wsqrsum(const double* x, const double* w, PetscInt n) {
  return sum4(n, [=](PetscInt i) {
    const double p = x[i] * w[i];
    return p * p;
  });
}

SEGMIX_MULTIVERSION double sum_of_differences(const double* r, const double* z, PetscInt n) {
  return sum4(n, [=](PetscInt i) { return r[i] - z[i]; });
}

SEGMIX_MULTIVERSION double dot_local(const double* x, const double* y, PetscInt n) {
  return sum4(n, [=](PetscInt i) { return x[i] * y[i]; });
}

// The sum over the ranks of x's communicator.
double global_sum(N_Vector x, double local) {
  MPI_Comm comm = MPI_COMM_NULL;
  must(PetscObjectGetComm(reinterpret_cast<PetscObject>(N_VGetVector_Petsc(x)), &comm),
       "PetscObjectGetComm");
  double global = 0.0;
  MPI_Allreduce(&local, &global, 1, MPI_DOUBLE, MPI_SUM, comm);
  return global;
}

sunrealtype wsqrsum_local(N_Vector x, N_Vector w) {
  const ReadArray xa(x), wa(w);
  return wsqrsum(xa.data(), wa.data(), local_length(x));
}

sunrealtype wrms_norm(N_Vector x, N_Vector w) {
  PetscInt n = 0;
  must(VecGetSize(N_VGetVector_Petsc(x), &n), "VecGetSize");
  return std::sqrt(global_sum(x, wsqrsum_local(x, w)) / static_cast<double>(n));
}

sunrealtype dot(N_Vector x, N_Vector y) {
  double local = 0.0;
  {
    const ReadArray xa(x), ya(y);
    local = dot_local(xa.data(), ya.data(), local_length(x));
  }
  return global_sum(x, local);
}

SEGMIX_MULTIVERSION void scale_add(double a, const double* x, const double* y, double* z,
                                   PetscInt n) {
  // z may be y (in place): element-wise, so safe to vectorise.
  SEGMIX_IVDEP
  for (PetscInt i = 0; i < n; ++i) z[i] = a * x[i] + y[i];
}

// Z_k = a_k x + Y_k, k < nv; Z_k may be Y_k.
int scale_add_multi(int nv, sunrealtype* a, N_Vector x, N_Vector* Y, N_Vector* Z) {
  const PetscInt n = local_length(x);
  const ReadArray xa(x);
  for (int k = 0; k < nv; ++k) {
    const WriteArray za(Z[k]);
    if (Y[k] == Z[k]) {
      scale_add(a[k], xa.data(), za.data(), za.data(), n);
    } else {
      const ReadArray ya(Y[k]);
      scale_add(a[k], xa.data(), ya.data(), za.data(), n);
    }
  }
  return 0;
}

}  // namespace

void shift_to_equal_sum(const double* r, double* z, PetscInt n) {
  if (n == 0) return;
  const double shift = sum_of_differences(r, z, n) / static_cast<double>(n);
  for (PetscInt i = 0; i < n; ++i) z[i] += shift;
}

void install_fast_petsc_ops(N_Vector v) {
  v->ops->nvwsqrsumlocal = wsqrsum_local;
  v->ops->nvwrmsnorm = wrms_norm;
  v->ops->nvscaleaddmulti = scale_add_multi;
  v->ops->nvdotprod = dot;
}

}  // namespace segmix::numerics2d::detail
