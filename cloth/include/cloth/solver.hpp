// Solver: advances cloth Instances in time with substepped XPBD ([Small] Algorithm 1: many
// substeps, one Gauss-Seidel iteration each), collision detection against the body at every
// substep (continuous against moving triangles), self-collision and explosion detection.
#pragma once

#include <memory>

#include "cloth/instance.hpp"
#include "core/status.hpp"

namespace figurine::cloth {

/// How a solver runs.
struct SolverOptions {
  /// Worker threads, 1..16 (1 = everything on the calling thread). With 2 or more, each colour
  /// of a phase and every per-particle pass is split between the threads.
  int threads = 1;
  /// Static body (no new positions since the last step): reuse each particle's body-triangle
  /// candidates of an earlier step while it stays within the radius they were searched over
  /// (a conservative superset, filtered to exactly what a fresh search finds). false = search
  /// afresh every step (for tests: the results are bit-identical either way).
  bool reuse_body_candidates = true;

  core::Status validate() const;
};

/// Steps instances; owns its worker threads (move-only).
class Solver {
 public:
  static core::Result<Solver> create(const SolverOptions& options = {});
  Solver(Solver&&) noexcept;
  Solver& operator=(Solver&&) noexcept;
  ~Solver();

  /// Advances `instance` by dt_s seconds (0 < dt_s ≤ 0.1; 1/60 is the shipped frame).
  /// Fails with kNumerical, naming the particle and the value, when a position becomes non-finite
  /// or a particle exceeds params().max_speed_m_s; the instance then holds the state before the
  /// step (call Instance::reset() to start over). Fails with kInvalidArgument for a bad dt_s.
  core::Status step(Instance& instance, float dt_s);

  int threads() const;

 private:
  Solver() = default;
  struct Pool;
  std::unique_ptr<Pool> m_pool;
};

}  // namespace figurine::cloth
