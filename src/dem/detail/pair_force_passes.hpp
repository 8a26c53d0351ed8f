#pragma once
// The two implementations of pass A of a DEM step, between which pair_forces (forces.hpp)
// chooses: plain scalar code (forces.cpp) and AVX-512, eight list entries at a time
// (pair_forces_avx512.cpp). Both compute the contact force of every entry of the half-list rows
// [begin, end) with the contract of pair_forces.

#include <cstdint>

#include "segmix/dem/forces.hpp"

namespace segmix::dem::detail {

/// pair_forces in plain scalar code, one entry at a time (any CPU).
void scalar_pair_forces(const ContactCoefficients& c, double dt, const PeriodicBox& box,
                        const Particles& p, NeighbourList& list, std::int64_t begin,
                        std::int64_t end, PairPassTarget target);

/// True when this CPU runs the AVX-512 kernel (AVX-512 F, DQ, VL and FMA).
bool avx512_pair_forces_available();

/// pair_forces in AVX-512; call only where avx512_pair_forces_available().
void avx512_pair_forces(const ContactCoefficients& c, double dt, const PeriodicBox& box,
                        const Particles& p, NeighbourList& list, std::int64_t begin,
                        std::int64_t end, PairPassTarget target);

}  // namespace segmix::dem::detail
