// What a contact law sees of one contact: geometry and relative motion, world frame.
// Built by the pair loops (sphere-sphere, sphere-wall), consumed by the law slots. `Real` is
// double (one contact) or simd::Pack (a batch, one contact per lane; core/simd.hpp).
#pragma once
#include "core/kernel.hpp"
#include "core/simd.hpp"
#include "core/vec3.hpp"
#include "state/contacts.hpp"

namespace grainlab::contact {

using simd::select;
using simd::sqrt;

template <class Real>
struct KinematicsT {
  using V = simd::Vec<Real>;
  V n;                 // unit normal, points from body b to body a
  Real overlap = 0;    // > 0 when penetrating [m]
  Real r_eff = 0;      // R* = Ra Rb / (Ra + Rb); a wall counts as R -> inf [m]
  Real m_eff = 0;      // m* = ma mb / (ma + mb) [kg]
  V v_rel;             // velocity of a's material point at the contact minus b's [m/s]
  V omega_rel;         // omega_a - omega_b [rad/s]
  V omega_mean;        // (omega_a + omega_b) / 2, spin of the contact frame [rad/s]
  Real dt = 0;         // [s]
};
using ContactKinematics = KinematicsT<double>;

// Output of a law: force on a (b gets the opposite) and a pure couple on a (rolling,
// twisting; b gets the opposite). Lever-arm torques are added by the caller.
template <class Real>
struct ResultT {
  simd::Vec<Real> force;   // [N]
  simd::Vec<Real> couple;  // [N m]
};
using ContactResult = ResultT<double>;

// The history springs of a batch (ContactHistory lane by lane); the scalar path uses
// ContactHistory itself.
struct PackHistory {
  simd::PackVec3 shear, roll;
  simd::Pack twist = 0;
};
template <class Real> struct HistoryOf { using type = ContactHistory; };
template <> struct HistoryOf<simd::Pack> { using type = PackHistory; };
template <class Real> using HistoryT = typename HistoryOf<Real>::type;

}  // namespace grainlab::contact
