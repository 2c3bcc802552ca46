// Test support: triplets a hand takes by construction (forward kinematics of random joints).
#pragma once

#include <trigrasp/ik/hand_ik.hpp>
#include <trigrasp/random.hpp>

#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>

namespace trigrasp::test {

template <class H>
typename HandIk<H>::Joints random_joints(const H& hand, Rng& rng, double margin = 0.0) {
  const auto lo = hand.lower_limits(), hi = hand.upper_limits();
  typename HandIk<H>::Joints q(lo.size());
  for (int j = 0; j < static_cast<int>(lo.size()); ++j) q[j] = lo[j] + (margin + (1 - 2 * margin) * rng.uniform()) * (hi[j] - lo[j]);
  return q;
}

inline Eigen::Matrix3d random_rotation(Rng& rng) {
  return Eigen::Quaterniond(rng.normal(), rng.normal(), rng.normal(), rng.normal()).normalized().toRotationMatrix();
}

// A triplet that the hand takes by construction: pads of a random configuration at a random palm
// pose, each normal against its pad's pushing direction, each contact one fingertip radius below
// its pad. The object: a small sphere at the contacts' centroid (the palm must stay outside it).
template <class H>
struct MadeTriplet {
  Triplet contacts;
  Ellipsoid object;
  bool palm_outside = true;
};
template <class H>
MadeTriplet<H> triplet_from_fk(const H& hand, Rng& rng) {
  const auto q = random_joints(hand, rng, 0.05);
  Eigen::Isometry3d palm = Eigen::Isometry3d::Identity();
  palm.linear() = random_rotation(rng);
  palm.translation() = Eigen::Vector3d(-0.3, 0.1, 0.05);
  const auto tips = hand.fingertips(q);
  MadeTriplet<H> m;
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (std::size_t f = 0; f < 3; ++f) {
    m.contacts[f].normal = -(palm.linear() * tips[f].push);
    m.contacts[f].position = palm * tips[f].position - hand.fingertip_radius() * m.contacts[f].normal;
    centroid += m.contacts[f].position / 3.0;
  }
  m.object = Ellipsoid::sphere(centroid, 0.01);
  m.palm_outside = detail::inflated(m.object, detail::palm_radius_of(hand)).level(palm * detail::palm_centre_of(hand)) > 1.0;
  return m;
}

struct RoundTrip {
  int tried = 0, solved = 0;
  double worst_error = 0.0;  ///< metres, pad centre to target, over the solved
};
/// Solves `tries` triplets made by forward kinematics (those whose palm is outside the object)
/// and checks every success independently, by forward kinematics of the returned joints at the
/// returned palm pose: pads on their targets (1 mm; a target is its contact plus the fingertip
/// radius and `standoff`, metres, along the normal), pushing into the surface, joints within
/// limits, palm outside, a proper rotation.
template <class Ik, class H>
RoundTrip round_trip(const Ik& ik, const H& hand, int tries, std::uint64_t seed, double standoff = 0.0) {
  Rng rng(seed);
  RoundTrip r;
  while (r.tried < tries) {
    const auto made = triplet_from_fk(hand, rng);
    if (!made.palm_outside) continue;
    ++r.tried;
    const auto s = ik.solve(made.contacts, made.object);
    if (!s.success()) continue;
    ++r.solved;
    const auto tips = hand.fingertips(s.joints);
    for (std::size_t f = 0; f < 3; ++f) {
      const auto& c = made.contacts[static_cast<std::size_t>(s.contact_of_finger[f])];
      const double error =
          (s.palm * tips[f].position - (c.position + (hand.fingertip_radius() + standoff) * c.normal)).norm();
      r.worst_error = std::max(r.worst_error, error);
      CHECK(error < 1e-3);
      CHECK((s.palm.linear() * tips[f].push).dot(c.normal) < 0.0);  // pushes into the surface
    }
    CHECK((s.joints.array() >= hand.lower_limits().array()).all());
    CHECK((s.joints.array() <= hand.upper_limits().array()).all());
    CHECK(made.object.level(s.palm * detail::palm_centre_of(hand)) >= 1.0 - 1e-3);
    CHECK(std::abs(s.palm.linear().determinant() - 1.0) < 1e-9);
  }
  return r;
}

}  // namespace trigrasp::test
