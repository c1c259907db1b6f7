// bench_garment_frames: the solver's cost per frame of a garment draped on the figurine, over many
// settled frames (issue 7's "T-shirt at <= 5 ms per frame once draped"), for profiling and for
// comparing solver versions bit for bit.
//   bench_garment_frames [FIGURINE.glb] [--garment NAME] [--size LABEL] [--edge-cm CM]
//                        [--threads N] [--warmup N] [--frames N]
// Drapes as garment::drape does (sewing, anchoring, then draping), but the rest test never fires
// (rest speed 1 nm/s), so after `warmup` draped frames (default 30, where bench_garment's settle phase
// ends) it times `frames` more (default 60): CPU (process, all threads) and wall ms per frame,
// the number of frames in which no particle moved (the solver asleep), and an FNV-1a hash of the
// final positions' bits (equal hashes: the same result, e.g. across thread counts or an old and a
// new solver). With FIGURINE_PERF_CTL=PATH (a FIFO given to `perf record --control fifo:PATH -D -1`)
// it writes "enable" when the timed frames start and "disable" when they end, so a profile holds
// the settled frames only (bench/cloth/profile_garment.sh).
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <string>
#include <vector>

#include "garment_glue.hpp"

using namespace figurine;

namespace {

bool parseInt(const char* flag, const char* text, long lo, long hi, long& out) {
  char* end = nullptr;
  out = std::strtol(text, &end, 10);
  if (end == text || *end != '\0' || out < lo || out > hi) {
    std::fprintf(stderr, "bench_garment_frames: %s = '%s' must be an integer in %ld..%ld\n", flag, text,
                 lo, hi);
    return false;
  }
  return true;
}

void perfControl(const char* what) {
  const char* path = std::getenv("FIGURINE_PERF_CTL");
  if (!path || !*path) return;
  if (std::FILE* f = std::fopen(path, "w")) {
    std::fprintf(f, "%s\n", what);
    std::fclose(f);
  }
}

}  // namespace

int main(int argc, char** argv) {
  std::string fig = std::string(FIGURINE_SOURCE_DIR) + "/assets/pools/female.glb";
  std::string name = "tshirt", size = "38";
  double edge = 1.0;
  long threads = 1, warmup = 30, frames = 60;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const bool has_value = i + 1 < argc;
    if ((a == "--garment" || a == "--size" || a == "--edge-cm" || a == "--threads" || a == "--warmup" ||
         a == "--frames") && !has_value) {
      std::fprintf(stderr, "bench_garment_frames: %s needs a value\n", a.c_str());
      return 2;
    }
    if (a == "--garment") {
      name = argv[++i];
    } else if (a == "--size") {
      size = argv[++i];
    } else if (a == "--edge-cm") {
      char* end = nullptr;
      edge = std::strtod(argv[++i], &end);
      if (*end != '\0' || !(edge >= 0.5 && edge <= 20.0)) {
        std::fprintf(stderr, "bench_garment_frames: --edge-cm = '%s' must be in 0.5..20\n", argv[i]);
        return 2;
      }
    } else if (a == "--threads") {
      if (!parseInt("--threads", argv[++i], 1, 16, threads)) return 2;
    } else if (a == "--warmup") {
      if (!parseInt("--warmup", argv[++i], 0, 10000, warmup)) return 2;
    } else if (a == "--frames") {
      if (!parseInt("--frames", argv[++i], 1, 10000, frames)) return 2;
    } else if (a.rfind("-", 0) == 0) {
      std::fprintf(stderr, "bench_garment_frames: unknown argument '%s'\n", a.c_str());
      return 2;
    } else {
      fig = a;
    }
  }
  auto pool = avatar::loadPool(fig);
  if (!pool) { std::fprintf(stderr, "bench_garment_frames: %s\n", pool.status().message().c_str()); return 2; }
  auto body = app::bodyFromFigurine(*pool, pool->base_member);
  if (!body) { std::fprintf(stderr, "bench_garment_frames: %s\n", body.status().message().c_str()); return 2; }
  auto rq = app::resolveGarment(name + ":" + size);
  if (!rq) { std::fprintf(stderr, "bench_garment_frames: %s\n", rq.status().message().c_str()); return 2; }

  garment::DrapeOptions o;
  o.edge_cm = static_cast<float>(edge);
  o.threads = static_cast<int>(threads);
  o.rest_speed_m_s = 1e-9f;  // never "at rest" in practice: every planned frame runs
  o.max_settle_frames = static_cast<int>(warmup + frames);
  const int first = o.sew_frames + (o.anchor ? o.anchor_frames : 0) + static_cast<int>(warmup);
  const int last = first + static_cast<int>(frames);
  std::clock_t c0 = 0, c1 = 0;
  std::chrono::steady_clock::time_point t0, t1;
  bool timed = false;  // frame `last` was reached
  std::vector<glm::vec3> prev;
  int still = 0;
  o.observe = [&](int frame, std::span<const glm::vec3> x) {
    if (frame > first && frame <= last) {
      still += std::memcmp(prev.data(), x.data(), x.size_bytes()) == 0;
    }
    if (frame >= first && frame <= last) prev.assign(x.begin(), x.end());
  };
  o.progress = [&](int frame, int) {
    if (frame == first) {
      perfControl("enable");
      c0 = std::clock();
      t0 = std::chrono::steady_clock::now();
    } else if (frame == last) {
      c1 = std::clock();
      t1 = std::chrono::steady_clock::now();
      timed = true;
      perfControl("disable");
    }
  };
  auto g = garment::drape(rq->pattern, rq->size, *body, o);
  if (!g) { std::fprintf(stderr, "bench_garment_frames: %s\n", g.status().message().c_str()); return 1; }
  if (!timed) {
    std::fprintf(stderr, "bench_garment_frames: the drape ended before frame %d (first timed frame %d): nothing timed\n",
                 last, first);
    return 1;
  }
  std::uint64_t hash = 1469598103934665603ull;  // FNV-1a 64 over the raw position bits
  const auto* bytes = reinterpret_cast<const unsigned char*>(prev.data());
  for (std::size_t k = 0; k < prev.size() * sizeof(glm::vec3); ++k) hash = (hash ^ bytes[k]) * 1099511628211ull;
  const double cpu_ms = 1e3 * static_cast<double>(c1 - c0) / CLOCKS_PER_SEC / static_cast<double>(frames);
  const double wall_ms = std::chrono::duration<double, std::milli>(t1 - t0).count() / static_cast<double>(frames);
  std::printf("garment %s:%s edge_cm %.1f threads %ld particles %zu warmup %ld frames %ld cpu_ms/frame %.3f "
              "wall_ms/frame %.3f still_frames %d hash %016llx\n",
              name.c_str(), size.c_str(), edge, threads, prev.size(), warmup, frames, cpu_ms, wall_ms, still,
              static_cast<unsigned long long>(hash));
  return 0;
}
