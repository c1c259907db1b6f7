// generate_pool: builds the procedural default pools (avatar/pool_generator.hpp) and writes them
// as .glb files, optionally with preview PNGs and a calibration report.
//   generate_pool --sex female|male --out POOL.glb [--preview PNG] [--report]
#include <cstdio>
#include <cstring>
#include <string>

#include "avatar/pool.hpp"
#include "avatar/pool_generator.hpp"
#include "preview.hpp"

using namespace figurine;

int main(int argc, char** argv) {
  std::string sex = "female", out, preview;
  bool report = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "generate_pool: %s needs a value\n", a.c_str());
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--sex") sex = next();
    else if (a == "--out") out = next();
    else if (a == "--preview") preview = next();
    else if (a == "--report") report = true;
    else {
      std::fprintf(stderr, "generate_pool: unknown argument '%s' (use --sex, --out, --preview, --report)\n", a.c_str());
      return 2;
    }
  }
  core::Result<avatar::Sex> s = avatar::parseSex(sex);
  if (!s) {
    std::fprintf(stderr, "generate_pool: --sex %s\n", s.status().message().c_str());
    return 2;
  }
  avatar::PoolGeneratorOptions opt;
  opt.sex = *s;
  core::Result<avatar::Pool> pool = avatar::generateDefaultPool(opt);
  if (!pool) {
    std::fprintf(stderr, "generate_pool: %s\n", pool.status().message().c_str());
    return 1;
  }
  const avatar::Pool& p = *pool;
  if (report) {
    std::printf("%s pool: %zu vertices, %zu triangles\n", avatar::sexName(p.sex), p.mesh.vertexCount(),
                p.mesh.triangleCount());
    for (const avatar::GirthTarget& t : avatar::girthTargets(p.sex)) {
      const int pi = p.findPlane(t.plane);
      if (pi < 0) continue;
      const avatar::CuttingPlane& cp = p.planes[pi];
      std::printf("  %-14s near %4zu", t.plane.c_str(), cp.near.size());
      const double want[3] = {t.thin_cm, t.average_cm, t.thick_cm};
      for (std::size_t m = 0; m < p.members.size(); ++m) {
        const avatar::HullFigures h = p.measurePlane(cp, p.members[m].positions);
        std::printf("  %s %6.1f/%6.1f (%4.1f x %4.1f)", p.members[m].name.c_str(), 100.0 * h.girth_m, want[m],
                    100.0 * h.width_m, 100.0 * h.depth_m);
      }
      std::printf("\n");
    }
    for (const avatar::VerticalMeasure& v : p.vertical)
      std::printf("  %-18s %6.1f cm\n", v.measurement.c_str(), 100.0 * p.verticalValue(v, p.members[1].positions));
  }
  if (!preview.empty()) {
    for (const avatar::PoolMember& m : p.members) {
      std::string path = preview;
      const auto dot = path.rfind('.');
      path = path.substr(0, dot) + "_" + m.name + (dot == std::string::npos ? ".png" : path.substr(dot));
      core::Status st = tools::writePreview(m.positions, p.mesh.indices, path);
      if (!st) {
        std::fprintf(stderr, "generate_pool: %s\n", st.message().c_str());
        return 1;
      }
    }
  }
  if (!out.empty()) {
    core::Status st = avatar::savePool(p, out);
    if (!st) {
      std::fprintf(stderr, "generate_pool: %s\n", st.message().c_str());
      return 1;
    }
  }
  return 0;
}
