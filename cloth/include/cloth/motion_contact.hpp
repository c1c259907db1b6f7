// MotionContact: a moving body's points (its vertices) against the cloth's triangles, after a
// solver step. The solver keeps cloth particles out of the body's triangles; a body feature
// smaller than the particle spacing (a hand, a wrist, the edge of a swinging forearm) can still
// pass through a cloth triangle between its three particles without ever meeting one. This pass
// finds such crossings over the step (continuous: point and triangle both move linearly from the
// step's start to its end) and body points that end closer to a cloth triangle than the contact
// thickness, and pushes the triangle's particles along the triangle normal so the point stays on
// the side of the cloth it started on (one-way coupling: the body is kinematic).
//
// resolve() works on the public Instance API only (positions, velocities, inverse masses), so it
// runs between Solver::step calls; resolveSubstep() runs inside the solver's substep loop from a
// cloth::SubstepHook. Cloth knows nothing of avatars: the body is a span of points.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include <glm/vec3.hpp>

#include "cloth/instance.hpp"
#include "core/status.hpp"

namespace figurine::cloth {

/// How body points push cloth triangles.
struct MotionContactOptions {
  /// A body point is kept at least this far from a cloth triangle on its own side (metres,
  /// 0..0.02). Below the solver's skin offset, so cloth resting on the body is left alone.
  float thickness_m = 0.0015f;
  /// Pushes larger than this are not applied (metres, > 0): the point was on the wrong side
  /// already or the crossing is not a contact (e.g. the triangle flipped).
  float max_push_m = 0.08f;
  /// Gauss-Seidel sweeps over the contacts found (1..8).
  int iterations = 2;
  /// Whether pushed particles take the push as velocity (push / dt), so the cloth moves on with
  /// the body part that pushed it instead of being hit again next step.
  bool add_velocity = true;

  /// Checks every field; the message names the field, the value and the rule.
  core::Status validate() const;
};

/// What one resolve() did.
struct MotionContactStats {
  int candidates = 0;   ///< (point, triangle) pairs tested exactly
  int crossings = 0;    ///< points that passed through a cloth triangle during the step
  int proximity = 0;    ///< points that ended within thickness_m of a triangle on their side
  float max_push_m = 0.0f;  ///< largest particle displacement applied
};

/// Body points against the triangles of one cloth. Keeps its working memory between calls, so
/// resolve() does not allocate once it has seen the largest problem.
class MotionContact {
 public:
  /// For `fabric`'s triangles (the cloth the instance simulates).
  static core::Result<MotionContact> create(const Fabric& fabric, const MotionContactOptions& options = {});

  /// One step: the cloth went from `cloth_start` (positions before Solver::step) to its current
  /// positions while the body points went from `body_start` to `body_end` (same count, finite),
  /// in `dt_s` seconds (> 0). `body_normals` (same count; outward, need not be unit) say which
  /// side of a point the cloth belongs on: outside. A point is only kept behind a cloth triangle
  /// it started behind (seen along its normal): where a coarse cloth's flat triangle cuts under a
  /// convex bump of the body, the point is already in front of it and is left to the solver's
  /// particle-triangle contacts (pushing that triangle inwards would drive cloth into the body).
  /// Moves cloth particles (and, with add_velocity, their velocities) so no point crossed a
  /// triangle or ends inside the thickness. Fails (nothing changed) on mismatched sizes,
  /// non-finite input or a bad dt_s.
  core::Result<MotionContactStats> resolve(Instance& cloth, std::span<const glm::vec3> cloth_start,
                                           std::span<const glm::vec3> body_start,
                                           std::span<const glm::vec3> body_end,
                                           std::span<const glm::vec3> body_normals, float dt_s);

  /// The same for one solver substep, on plain spans, for a cloth::SubstepHook: the cloth went
  /// from `cloth_start` (Instance::substepStartPositions()) to `cloth_end`
  /// (Instance::substepPositions(), moved in place; the solver then takes the velocities from the
  /// positions, so add_velocity does not apply) while the points went from `body_start` to
  /// `body_end`. Run inside the substep loop, right after the solver's particle-triangle collider
  /// pass, the two contact kinds are resolved together at the substep's resolution. Particles of
  /// inverse mass 0 are not moved. Fails (nothing changed) on mismatched sizes or non-finite input.
  core::Result<MotionContactStats> resolveSubstep(std::span<const glm::vec3> cloth_start,
                                                  std::span<glm::vec3> cloth_end,
                                                  std::span<const float> inverse_masses,
                                                  std::span<const glm::vec3> body_start,
                                                  std::span<const glm::vec3> body_end,
                                                  std::span<const glm::vec3> body_normals);

  const MotionContactOptions& options() const { return m_options; }

 private:
  MotionContact() = default;
  core::Status checkInput(std::size_t particles, std::span<const glm::vec3> cloth_start,
                          std::span<const glm::vec3> body_start, std::span<const glm::vec3> body_end,
                          std::span<const glm::vec3> body_normals, float dt_s) const;
  void buildGrid(std::span<const glm::vec3> x0, std::span<const glm::vec3> x1);
  // Finds the (point, triangle) contacts of the motion x0 -> x1 into m_contacts.
  void detect(std::span<const glm::vec3> x0, std::span<const glm::vec3> x1, std::span<const glm::vec3> body_start,
              std::span<const glm::vec3> body_end, std::span<const glm::vec3> body_normals, MotionContactStats& st);
  // Projects m_contacts on x (in place).
  void project(std::span<glm::vec3> x, std::span<const float> w, std::span<const glm::vec3> body_end,
               MotionContactStats& st) const;

  MotionContactOptions m_options;
  std::vector<std::uint32_t> m_tris;
  std::size_t m_particles = 0;
  // Hash grid of the triangles' swept boxes (Teschner et al. 2003, §4.1 hashing), CSR.
  float m_inv_cell = 1.0f;
  std::uint32_t m_table = 1;
  std::vector<std::uint32_t> m_cell_start, m_cell_items, m_cursor;
  std::vector<glm::vec3> m_tri_lo, m_tri_hi;
  std::vector<std::uint32_t> m_mark;
  glm::vec3 m_all_lo{0.0f}, m_all_hi{0.0f};
  struct Contact {
    std::uint32_t point;
    std::uint32_t tri;
    float side;  // +1 / -1: the side of the triangle (along its normal) the point must stay on
  };
  std::vector<Contact> m_contacts;
  std::vector<glm::vec3> m_x, m_v;
};

}  // namespace figurine::cloth
