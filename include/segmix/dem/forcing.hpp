#pragma once
// Forcing: what a particular cell adds to the engine's step beyond the contacts and gravity
// (docs/dem.md sections 1-3). Two kinds, because they enter the step differently:
//
//   body forcing  a force linear in the particle's own velocity, per component c,
//                   F_c = b_c - A_c v_c      (b in N, A >= 0 in N s/m; both may depend on x)
//                 which pass B takes implicitly in v, stable for any A:
//                   v_c(n+1) = [v_c(n) + (F_c,other + b_c) dt/m] / (1 + A_c dt/m)
//                 A term fills b and A for a block of up to kForcingBlock particles at once (one
//                 virtual call per block, not per particle); several terms add up in the order
//                 they were added. A component no term acts on is integrated explicitly:
//                   v_c(n+1) = v_c(n) + F_c,other dt/m.
//                 The shear cell's stabilising drag is one (Stabiliser, below):
//                   F_x = A_i (gdot y - u_x),  A_i = k_A P(y) d_i^2 / (gdot d_bar),
//                   P(y) = P + rho_B g (h_s - y)   (contact_kernels.hpp: stabilising_*),
//                 i.e. b_x = A_i gdot y, A_x = A_i. A chute's tilted gravity would be another
//                 (b_x = m g sin theta, A = 0), a fluid drag a third.
//   moving wall   a boundary with its own equation of motion, fed by the exact sum of the
//                 particles' push on it (the scheduler's fixed-point sum, so every thread that
//                 advances its own copy gets the same bits). The shear cell's top wall:
//                   M dv/dt = F_push - M g - M c v  (c: drag rate, while settling only),
//                 symplectic Euler with the drag implicit:
//                   v(n+1) = [v(n) + (F_push - M g)/M dt] / (1 + c dt),  y += v(n+1) dt
//
// Each term owns its state and writes and reads its own group of a checkpoint (docs/dem.md
// section 5), named by the term.

#include <cstdint>
#include <memory>
#include <vector>

#include "segmix/dem/contact_kernels.hpp"

namespace segmix::io {
class H5Group;
}

namespace segmix::dem {

struct Particles;

/// Particles per call of a body-forcing term (pass B evaluates the terms block by block). 256
/// and not 64: interleaved A/B on the 19,440-grain cell, 1 thread, 64 cost 3 % against the
/// drag computed inline, 256 0.5 % (docs/dem.md section 3); the rows take 12 kB of L1.
inline constexpr int kForcingBlock = 256;

/// Components a body-forcing term acts on (bit mask).
enum ForcingComponent : unsigned { kForcingX = 1u, kForcingY = 2u, kForcingZ = 4u };

/// b (N) and A (N s/m) of F = b - A v for the particles of one block, [component][particle].
struct LinearForceBlock {
  alignas(64) double b[3][kForcingBlock];
  alignas(64) double A[3][kForcingBlock];
};

/// v(n+1) of one component under F = F_other + b - A v(n+1): a = dt/m (s/kg).
inline double implicit_velocity(double v, double f_other, double b, double A, double a) {
  return (v + (f_other + b) * a) / (1.0 + A * a);
}

/// A body force linear in the particle's velocity (see the top of this file).
class BodyForcing {
 public:
  virtual ~BodyForcing() = default;
  virtual std::unique_ptr<BodyForcing> clone() const = 0;
  /// The term's name: its checkpoint group, and how messages name it.
  virtual const char* name() const = 0;
  /// The components the term acts on now (ForcingComponent bits); 0: the engine skips it.
  virtual unsigned components() const = 0;
  /// Add b and A of the particles [begin, end) of p, end - begin <= kForcingBlock, to
  /// out.b[c][i - begin] and out.A[c][i - begin] for the components it acts on. Reads the
  /// state at the start of the step (pass B calls it before it integrates the block).
  virtual void add(const Particles& p, std::int64_t begin, std::int64_t end,
                   LinearForceBlock& out) const = 0;
  /// Every field, to / from the checkpoint group `g` (read: config::InputError if one is
  /// missing or of other units).
  virtual void write_checkpoint(const io::H5Group& g) const = 0;
  virtual void read_checkpoint(const io::H5Group& g) = 0;
};

/// The body-forcing terms of an engine, in the order they add up; copies clone the terms.
class ForcingTerms {
 public:
  ForcingTerms() = default;
  ForcingTerms(const ForcingTerms& o) { *this = o; }
  ForcingTerms& operator=(const ForcingTerms& o) {
    if (this == &o) return *this;
    std::vector<std::unique_ptr<BodyForcing>> t;
    t.reserve(o.terms_.size());
    for (const auto& x : o.terms_) t.push_back(x->clone());
    terms_ = std::move(t);
    return *this;
  }
  ForcingTerms(ForcingTerms&&) noexcept = default;
  ForcingTerms& operator=(ForcingTerms&&) noexcept = default;
  ~ForcingTerms() = default;

  /// Append a term; the reference stays valid while the term is in this set.
  template <class T>
  T& add(T term) {
    auto p = std::make_unique<T>(std::move(term));
    T& ref = *p;
    terms_.push_back(std::move(p));
    return ref;
  }
  /// The first term of type T, or nullptr.
  template <class T>
  T* find() {
    for (auto& t : terms_)
      if (auto* p = dynamic_cast<T*>(t.get())) return p;
    return nullptr;
  }
  template <class T>
  const T* find() const {
    for (const auto& t : terms_)
      if (const auto* p = dynamic_cast<const T*>(t.get())) return p;
    return nullptr;
  }
  const std::vector<std::unique_ptr<BodyForcing>>& terms() const noexcept { return terms_; }
  /// The union of the terms' components now.
  unsigned components() const {
    unsigned c = 0;
    for (const auto& t : terms_) c |= t->components();
    return c;
  }

 private:
  std::vector<std::unique_ptr<BodyForcing>> terms_;
};

/// The top wall: a flat frictional plane of mass M, free in y, translating at ux in x.
struct TopWall {
  double y = 0.0;        // m, position
  double vy = 0.0;       // m/s, vertical velocity
  double ux = 0.0;       // m/s, imposed streamwise velocity
  double mass = 0.0;     // kg, M = P l w / g
  double force = 0.0;    // N, y-force of the particles on the wall at the last evaluation
  bool fixed = false;    // held in place (not integrated), e.g. while the bed first settles
  double damping = 0.0;  // 1/s, drag rate on vy (implicit), used only while settling; default 0

  /// One step under the particles' push (N, upward), gravity g (m/s^2), time step dt (s).
  void advance(double push, double gravity, double dt) {
    force = push;
    if (mass > 0.0 && !fixed) {
      const double fy = force - mass * gravity;
      vy = (vy + fy / mass * dt) / (1.0 + damping * dt);
      y += vy * dt;
    }
  }

  /// Every field, to / from the checkpoint group `g` (as BodyForcing's).
  void write_checkpoint(const io::H5Group& g) const;
  static TopWall read_checkpoint(const io::H5Group& g);
};

/// Streamwise stabilising drag F_x = A_i (gdot y - u_x), A_i = k_A P(y) d_i^2/(gdot d_bar),
/// P(y) = P_top + rho_B g (h - y): b_x = A_i gdot y, A_x = A_i. Checkpoint group "stabiliser".
class Stabiliser final : public BodyForcing {
 public:
  bool active = false;      // applied only while shearing
  double gain = 0.0;        // -, k_A
  double shear_rate = 0.0;  // 1/s, gdot
  double d_bar = 0.0;       // m
  double p_top = 0.0;       // Pa, overburden P
  double rho_B_g = 0.0;     // Pa/m, rho_B g
  double height = 0.0;      // m, h

  std::unique_ptr<BodyForcing> clone() const override {
    return std::make_unique<Stabiliser>(*this);
  }
  const char* name() const override { return "stabiliser"; }
  unsigned components() const override { return active ? kForcingX : 0u; }
  void add(const Particles& p, std::int64_t begin, std::int64_t end,
           LinearForceBlock& out) const override;
  void write_checkpoint(const io::H5Group& g) const override;
  void read_checkpoint(const io::H5Group& g) override;
};

}  // namespace segmix::dem
