#include "cloth/instance.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include <glm/geometric.hpp>

#include "scratch.hpp"

namespace figurine::cloth {

using core::Result;
using core::Status;

namespace {

bool finite(const glm::vec3& v) {
  return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

std::string num(float v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", static_cast<double>(v));
  return buf;
}

Status rangeCheck(const char* name, float v, float lo, float hi) {
  if (!std::isfinite(v) || v < lo || v > hi)
    return Status::invalidArgument(std::string(name) + " = " + num(v) + ": must be within [" +
                                   num(lo) + ", " + num(hi) + "]");
  return Status::ok();
}

Status checkPoints(const char* name, std::span<const glm::vec3> p) {
  for (std::size_t k = 0; k < p.size(); ++k)
    if (!finite(p[k]))
      return Status::invalidArgument(std::string(name) + "[" + std::to_string(k) +
                                     "] is not finite");
  return Status::ok();
}

}  // namespace

Status SimParams::validate() const {
  if (!finite(gravity_m_s2) || glm::length(gravity_m_s2) > 1000.0f)
    return Status::invalidArgument("gravity_m_s2 = (" + num(gravity_m_s2.x) + ", " +
                                   num(gravity_m_s2.y) + ", " + num(gravity_m_s2.z) +
                                   "): must be finite and at most 1000 m/s² long");
  if (substeps < 1 || substeps > 256)
    return Status::invalidArgument("substeps = " + std::to_string(substeps) +
                                   ": must be within [1, 256]");
  if (strain_limit_iterations < 0 || strain_limit_iterations > 16)
    return Status::invalidArgument("strain_limit_iterations = " +
                                   std::to_string(strain_limit_iterations) +
                                   ": must be within [0, 16]");
  FIG_RETURN_IF_ERROR(rangeCheck("max_stretch", max_stretch, 0.0f, 1.0f));
  FIG_RETURN_IF_ERROR(rangeCheck("stretch_compliance", stretch_compliance, 0.0f, 1e3f));
  FIG_RETURN_IF_ERROR(rangeCheck("shear_compliance", shear_compliance, 0.0f, 1e3f));
  FIG_RETURN_IF_ERROR(rangeCheck("bend_compliance", bend_compliance, 0.0f, 1e3f));
  FIG_RETURN_IF_ERROR(rangeCheck("tether_slack", tether_slack, 0.0f, 1.0f));
  FIG_RETURN_IF_ERROR(rangeCheck("damping_per_s", damping_per_s, 0.0f, 1e3f));
  FIG_RETURN_IF_ERROR(rangeCheck("rest_damping_per_s", rest_damping_per_s, 0.0f, 1e3f));
  if (!std::isfinite(rest_speed_m_s) || rest_speed_m_s <= 0.0f || rest_speed_m_s > 10.0f)
    return Status::invalidArgument("rest_speed_m_s = " + num(rest_speed_m_s) +
                                   ": must be within (0, 10]");
  FIG_RETURN_IF_ERROR(rangeCheck("hold_speed_m_s", hold_speed_m_s, 0.0f, 1.0f));
  FIG_RETURN_IF_ERROR(rangeCheck("hold_release_m_s2", hold_release_m_s2, 0.0f, 1000.0f));
  if (hold_substeps < 1 || hold_substeps > 10000)
    return Status::invalidArgument("hold_substeps = " + std::to_string(hold_substeps) +
                                   ": must be within [1, 10000]");
  FIG_RETURN_IF_ERROR(rangeCheck("drag_coefficient", drag_coefficient, 0.0f, 10.0f));
  FIG_RETURN_IF_ERROR(rangeCheck("skin_offset_m", skin_offset_m, 0.0f, 0.05f));
  FIG_RETURN_IF_ERROR(rangeCheck("static_friction", static_friction, 0.0f, 2.0f));
  FIG_RETURN_IF_ERROR(rangeCheck("dynamic_friction", dynamic_friction, 0.0f, 2.0f));
  if (dynamic_friction > static_friction)
    return Status::invalidArgument("dynamic_friction = " + num(dynamic_friction) +
                                   " must not exceed static_friction = " + num(static_friction));
  if (!std::isfinite(max_body_depth_m) || max_body_depth_m <= 0.0f || max_body_depth_m > 1.0f)
    return Status::invalidArgument("max_body_depth_m = " + num(max_body_depth_m) +
                                   ": must be within (0, 1]");
  FIG_RETURN_IF_ERROR(rangeCheck("self_thickness_m", self_thickness_m, 0.0f, 0.1f));
  FIG_RETURN_IF_ERROR(rangeCheck("sleep_speed_m_s", sleep_speed_m_s, 0.0f, 10.0f));
  if (sleep_steps < 1 || sleep_steps > 100000)
    return Status::invalidArgument("sleep_steps = " + std::to_string(sleep_steps) +
                                   ": must be within [1, 100000]");
  if (!std::isfinite(max_speed_m_s) || max_speed_m_s <= 0.0f)
    return Status::invalidArgument("max_speed_m_s = " + num(max_speed_m_s) +
                                   ": must be finite and > 0");
  return Status::ok();
}

Instance::Instance(Instance&&) noexcept = default;
Instance& Instance::operator=(Instance&&) noexcept = default;
Instance::~Instance() = default;

Result<Instance> Instance::create(std::shared_ptr<const Fabric> fabric,
                                  std::span<const glm::vec3> initial_positions) {
  if (!fabric) return Status::invalidArgument("fabric is null");
  const std::size_t n = fabric->particleCount();
  if (!initial_positions.empty() && initial_positions.size() != n)
    return Status::invalidArgument("initial_positions: " +
                                   std::to_string(initial_positions.size()) +
                                   " points, the fabric has " + std::to_string(n) + " particles");
  FIG_RETURN_IF_ERROR(checkPoints("initial_positions", initial_positions));
  Instance inst;
  inst.m_fabric = std::move(fabric);
  if (initial_positions.empty()) {
    const auto rest = inst.m_fabric->restPositions();
    inst.m_x.assign(rest.begin(), rest.end());
  } else {
    inst.m_x.assign(initial_positions.begin(), initial_positions.end());
  }
  inst.m_x_initial = inst.m_x;
  inst.m_v.assign(n, glm::vec3(0.0f));
  inst.m_w_free.resize(n);
  const auto m = inst.m_fabric->masses();
  for (std::size_t k = 0; k < n; ++k) inst.m_w_free[k] = 1.0f / m[k];
  inst.m_w = inst.m_w_free;
  inst.m_pin_target = inst.m_x;
  inst.m_pin_moving.assign(n, 0);
  inst.m_scratch = std::make_unique<Scratch>();
  return inst;
}

Status Instance::setPositions(std::span<const glm::vec3> positions) {
  if (positions.size() != m_x.size())
    return Status::invalidArgument("positions: " + std::to_string(positions.size()) +
                                   " points, the instance has " + std::to_string(m_x.size()));
  FIG_RETURN_IF_ERROR(checkPoints("positions", positions));
  m_x.assign(positions.begin(), positions.end());
  for (std::size_t k = 0; k < m_x.size(); ++k)
    if (m_w[k] == 0.0f) m_pin_target[k] = m_x[k];
  wake();
  return Status::ok();
}

Status Instance::setVelocities(std::span<const glm::vec3> velocities_m_s) {
  if (velocities_m_s.size() != m_v.size())
    return Status::invalidArgument("velocities: " + std::to_string(velocities_m_s.size()) +
                                   " vectors, the instance has " + std::to_string(m_v.size()));
  FIG_RETURN_IF_ERROR(checkPoints("velocities", velocities_m_s));
  m_v.assign(velocities_m_s.begin(), velocities_m_s.end());
  wake();
  return Status::ok();
}

Status Instance::setPinned(std::span<const std::uint32_t> particles) {
  for (std::size_t k = 0; k < particles.size(); ++k)
    if (particles[k] >= m_x.size())
      return Status::invalidArgument("pinned[" + std::to_string(k) + "] = " +
                                     std::to_string(particles[k]) + ": must be below " +
                                     std::to_string(m_x.size()) + " (the particle count)");
  m_w = m_w_free;
  std::fill(m_pin_moving.begin(), m_pin_moving.end(), 0);
  for (std::uint32_t p : particles) {
    m_w[p] = 0.0f;
    m_v[p] = glm::vec3(0.0f);
    m_pin_target[p] = m_x[p];
  }
  rebuildTethers();
  wake();
  return Status::ok();
}

Status Instance::movePinned(std::uint32_t particle, const glm::vec3& position) {
  if (particle >= m_x.size())
    return Status::invalidArgument("particle = " + std::to_string(particle) + ": must be below " +
                                   std::to_string(m_x.size()));
  if (m_w[particle] != 0.0f)
    return Status::invalidArgument("particle = " + std::to_string(particle) +
                                   ": is not pinned (setPinned first)");
  if (!finite(position))
    return Status::invalidArgument("position of pinned particle " + std::to_string(particle) +
                                   " is not finite");
  m_pin_target[particle] = position;
  m_pin_moving[particle] = 1;
  wake();
  return Status::ok();
}

void Instance::rebuildTethers() {
  // Long-range attachments ([LRA] §3): every free particle is tied to its two nearest pinned
  // particles, with the rest-shape Euclidean distance as the maximum length (Kim 2012 uses the
  // Euclidean distance for cloth whose rest shape is flat; for curved rest shapes it is a lower
  // bound of the geodesic one, so the tether may engage early — hence the slack).
  m_tethers.clear();
  std::vector<std::uint32_t> pins;
  for (std::uint32_t k = 0; k < m_w.size(); ++k)
    if (m_w[k] == 0.0f) pins.push_back(k);
  if (pins.empty()) return;
  const auto rest = m_fabric->restPositions();
  for (std::uint32_t k = 0; k < m_w.size(); ++k) {
    if (m_w[k] == 0.0f) continue;
    float best[2] = {std::numeric_limits<float>::max(), std::numeric_limits<float>::max()};
    std::uint32_t arg[2] = {0, 0};
    for (std::uint32_t p : pins) {
      const float d = glm::length(rest[k] - rest[p]);
      if (d < best[0]) {
        best[1] = best[0];
        arg[1] = arg[0];
        best[0] = d;
        arg[0] = p;
      } else if (d < best[1]) {
        best[1] = d;
        arg[1] = p;
      }
    }
    for (int s = 0; s < 2; ++s)
      if (best[s] < std::numeric_limits<float>::max()) m_tethers.push_back({k, arg[s], best[s]});
  }
}

Status Instance::setParams(const SimParams& params) {
  FIG_RETURN_IF_ERROR(params.validate());
  m_params = params;
  wake();
  return Status::ok();
}

Status Instance::setBodyMesh(std::span<const glm::vec3> positions_m,
                             std::span<const std::uint32_t> indices) {
  if (indices.size() % 3 != 0)
    return Status::invalidArgument("body indices: " + std::to_string(indices.size()) +
                                   ", must be a multiple of 3");
  for (std::size_t k = 0; k < indices.size(); ++k)
    if (indices[k] >= positions_m.size())
      return Status::invalidArgument("body indices[" + std::to_string(k) + "] = " +
                                     std::to_string(indices[k]) + ": must be below " +
                                     std::to_string(positions_m.size()) + " (the vertex count)");
  FIG_RETURN_IF_ERROR(checkPoints("body positions", positions_m));
  m_body_now.assign(positions_m.begin(), positions_m.end());
  m_body_prev = m_body_now;
  m_body_indices.assign(indices.begin(), indices.end());
  ++m_body_version;
  wake();
  return Status::ok();
}

Status Instance::updateBodyPositions(std::span<const glm::vec3> positions_m) {
  if (positions_m.size() != m_body_now.size())
    return Status::invalidArgument("body positions: " + std::to_string(positions_m.size()) +
                                   " points, the body mesh has " +
                                   std::to_string(m_body_now.size()));
  FIG_RETURN_IF_ERROR(checkPoints("body positions", positions_m));
  if (std::equal(positions_m.begin(), positions_m.end(), m_body_now.begin())) {
    m_body_prev = m_body_now;  // not moving: the body stays static, its hash is reused
    return Status::ok();
  }
  m_body_prev.swap(m_body_now);
  m_body_now.assign(positions_m.begin(), positions_m.end());
  ++m_body_version;
  wake();
  return Status::ok();
}

Status Instance::teleportBodyPositions(std::span<const glm::vec3> positions_m) {
  if (positions_m.size() != m_body_now.size())
    return Status::invalidArgument("body positions: " + std::to_string(positions_m.size()) +
                                   " points, the body mesh has " +
                                   std::to_string(m_body_now.size()));
  FIG_RETURN_IF_ERROR(checkPoints("body positions", positions_m));
  m_body_now.assign(positions_m.begin(), positions_m.end());
  m_body_prev = m_body_now;
  ++m_body_version;
  wake();
  return Status::ok();
}

Status Instance::setSpheres(std::span<const Sphere> spheres) {
  for (std::size_t k = 0; k < spheres.size(); ++k)
    if (!finite(spheres[k].center) || !std::isfinite(spheres[k].radius_m) ||
        spheres[k].radius_m <= 0.0f)
      return Status::invalidArgument("spheres[" + std::to_string(k) + "]: radius_m = " +
                                     num(spheres[k].radius_m) +
                                     ", centre and radius must be finite and radius > 0");
  m_spheres.assign(spheres.begin(), spheres.end());
  wake();
  return Status::ok();
}

Status Instance::setCapsules(std::span<const Capsule> capsules) {
  for (std::size_t k = 0; k < capsules.size(); ++k)
    if (!finite(capsules[k].a) || !finite(capsules[k].b) || !std::isfinite(capsules[k].radius_m) ||
        capsules[k].radius_m <= 0.0f)
      return Status::invalidArgument("capsules[" + std::to_string(k) + "]: radius_m = " +
                                     num(capsules[k].radius_m) +
                                     ", end points and radius must be finite and radius > 0");
  m_capsules.assign(capsules.begin(), capsules.end());
  wake();
  return Status::ok();
}

Result<std::uint32_t> Instance::addSeam(std::uint32_t i, std::uint32_t j, float target_length_m,
                                        float compliance) {
  const std::size_t n = m_x.size();
  if (i >= n || j >= n || i == j)
    return Status::invalidArgument("seam (" + std::to_string(i) + ", " + std::to_string(j) +
                                   "): particles must differ and be below " + std::to_string(n));
  FIG_RETURN_IF_ERROR(rangeCheck("seam target_length_m", target_length_m, 0.0f, 10.0f));
  FIG_RETURN_IF_ERROR(rangeCheck("seam compliance", compliance, 0.0f, 1e3f));
  m_seams.push_back({i, j, target_length_m, compliance});
  const std::uint64_t key = (static_cast<std::uint64_t>(std::min(i, j)) << 32) | std::max(i, j);
  auto& keys = m_scratch->seam_keys;
  keys.insert(std::upper_bound(keys.begin(), keys.end(), key), key);
  wake();
  return static_cast<std::uint32_t>(m_seams.size() - 1);
}

Status Instance::setSeamLength(std::uint32_t seam, float target_length_m) {
  if (seam >= m_seams.size())
    return Status::invalidArgument("seam = " + std::to_string(seam) + ": there are " +
                                   std::to_string(m_seams.size()) + " seams");
  FIG_RETURN_IF_ERROR(rangeCheck("seam target_length_m", target_length_m, 0.0f, 10.0f));
  m_seams[seam].length_m = target_length_m;
  wake();
  return Status::ok();
}

Result<std::uint32_t> Instance::addAttachment(std::uint32_t i, const glm::vec3& target_m,
                                              float compliance) {
  if (i >= m_x.size())
    return Status::invalidArgument("attachment particle = " + std::to_string(i) +
                                   ": must be below " + std::to_string(m_x.size()));
  if (!finite(target_m)) return Status::invalidArgument("attachment target is not finite");
  FIG_RETURN_IF_ERROR(rangeCheck("attachment compliance", compliance, 0.0f, 1e3f));
  m_attachments.push_back({i, target_m, compliance});
  wake();
  return static_cast<std::uint32_t>(m_attachments.size() - 1);
}

Status Instance::setAttachmentTarget(std::uint32_t attachment, const glm::vec3& target_m) {
  if (attachment >= m_attachments.size())
    return Status::invalidArgument("attachment = " + std::to_string(attachment) + ": there are " +
                                   std::to_string(m_attachments.size()) + " attachments");
  if (!finite(target_m)) return Status::invalidArgument("attachment target is not finite");
  m_attachments[attachment].target = target_m;
  wake();
  return Status::ok();
}

void Instance::setSubstepHook(SubstepHook hook) {
  m_substep_hook = std::move(hook);
  wake();
}

std::span<const glm::vec3> Instance::substepStartPositions() const { return m_scratch->x_prev; }

void Instance::reset() {
  m_x = m_x_initial;
  std::fill(m_v.begin(), m_v.end(), glm::vec3(0.0f));
  for (std::size_t k = 0; k < m_x.size(); ++k) {
    m_pin_target[k] = m_x[k];
    m_pin_moving[k] = 0;
  }
  m_scratch->contact.clear();
  m_scratch->hold_count.clear();
  m_stats = {};
  wake();
}

}  // namespace figurine::cloth
