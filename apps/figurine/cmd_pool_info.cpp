// figurine pool-info: describes a pool of base figurines — members, vertex and triangle counts,
// bones, and per cutting plane the measurements it carries with their range over the members
// (the paper's Table 1 and the reachable input ranges of Grabbe 2003 §4.2.5). Girths are hull
// perimeters of the near vertices projected into the plane (eqs. 12-13), widths and depths the
// hull's extent along the tag vector (eq. 14).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include <nlohmann/json.hpp>

#include "args.hpp"
#include "avatar/pool.hpp"
#include "commands.hpp"

namespace figurine::app {
namespace {

constexpr const char* kCommand = "pool-info";
/// A measurement whose range over the members is below this (cm) is reported as fixed.
constexpr double kFixedRangeCm = 0.05;

void printHelp() {
  std::printf(
      "usage: figurine pool-info POOL.glb [--json]\n"
      "\n"
      "Describes a pool of base figurines (e.g. assets/pools/female.glb or one written by\n"
      "figurine import-makehuman): members, vertex and triangle counts, bones, and every cutting\n"
      "plane with the measurements it carries and their range (cm) over the members.\n"
      "  --json   one JSON object: {\"sex\", \"members\", \"vertices\", \"triangles\", \"bones\",\n"
      "           \"planes\": [{\"name\", \"bone\", \"cut\", \"measurements\": [{\"name\", \"min_cm\",\n"
      "           \"max_cm\"[, \"fixed\": true]}]}]}; \"fixed\" marks a measurement that no member\n"
      "           changes (range below 0.05 cm), which a figurine keeps at the base member's value\n");
}

double round1(double v) { return std::round(v * 10.0) / 10.0; }

}  // namespace

int cmdPoolInfo(int argc, const char* const* argv) {
  ArgSpec spec;
  spec.command = kCommand;
  spec.flags = {"json", "help"};
  spec.min_positional = 1;
  spec.max_positional = 1;
  spec.positional_name = "POOL.glb";
  int exit_code = 0;
  std::optional<Args> args = parseCommand(spec, argc, argv, printHelp, exit_code);
  if (!args) return exit_code;
  core::Result<avatar::Pool> loaded = avatar::loadPool(args->positional()[0]);
  if (!loaded) return failUsage(kCommand, loaded.status());
  const avatar::Pool& pool = *loaded;

  struct Range { std::string name; double lo, hi; };
  std::vector<std::vector<Range>> ranges;
  for (const avatar::CuttingPlane& p : pool.planes) {
    std::vector<Range> r;
    for (const avatar::PlaneMeasurement& m : p.measurements) {
      double lo = 1e30, hi = -1e30;
      for (const avatar::PoolMember& member : pool.members) {
        const double v = 100.0 * pool.planeValue(p, m, member.positions);
        lo = std::min(lo, v);
        hi = std::max(hi, v);
      }
      r.push_back({m.name, lo, hi});
    }
    ranges.push_back(std::move(r));
  }

  if (args->has("json")) {
    nlohmann::json j;
    j["sex"] = avatar::sexName(pool.sex);
    j["members"] = nlohmann::json::array();
    for (const avatar::PoolMember& m : pool.members) j["members"].push_back(m.name);
    j["vertices"] = pool.mesh.vertexCount();
    j["triangles"] = pool.mesh.triangleCount();
    j["bones"] = nlohmann::json::array();
    for (const avatar::Bone& b : pool.skeleton.bones) j["bones"].push_back(b.name);
    j["planes"] = nlohmann::json::array();
    for (std::size_t i = 0; i < pool.planes.size(); ++i) {
      const avatar::CuttingPlane& p = pool.planes[i];
      nlohmann::json ms = nlohmann::json::array();
      for (const Range& r : ranges[i])
      {
        nlohmann::json mj = {{"name", r.name}, {"min_cm", round1(r.lo)}, {"max_cm", round1(r.hi)}};
        // No member changes it (e.g. MakeHuman's weight targets leave the head as it is): the
        // builder cannot impose it and keeps the base figurine's value.
        if (r.hi - r.lo < kFixedRangeCm) mj["fixed"] = true;
        ms.push_back(std::move(mj));
      }
      j["planes"].push_back({{"name", p.name},
                             {"bone", pool.skeleton.bones[p.bone].name},
                             {"cut", std::round(p.cut * 1000.0) / 1000.0},
                             {"measurements", ms}});
    }
    std::printf("%s\n", j.dump(2).c_str());
    return 0;
  }
  std::printf("pool: %s (%s)\n", args->positional()[0].c_str(), avatar::sexName(pool.sex));
  std::printf("members:");
  for (const avatar::PoolMember& m : pool.members)
    std::printf(" %s%s", m.name.c_str(), &m == &pool.members[pool.base_member] ? " (base)" : "");
  std::printf("\nvertices: %zu   triangles: %zu   bones: %zu   planes: %zu   areas: %zu   landmarks: %zu\n",
              pool.mesh.vertexCount(), pool.mesh.triangleCount(), pool.skeleton.bones.size(),
              pool.planes.size(), pool.areas.size(), pool.landmarks.size());
  std::printf("bones:");
  for (const avatar::Bone& b : pool.skeleton.bones) std::printf(" %s", b.name.c_str());
  std::printf("\n\n%-14s %-12s %5s %-5s %-22s %8s %8s\n", "plane", "bone", "cut", "set", "measurement",
              "min cm", "max cm");
  for (std::size_t i = 0; i < pool.planes.size(); ++i) {
    const avatar::CuttingPlane& p = pool.planes[i];
    for (std::size_t k = 0; k < ranges[i].size(); ++k) {
      const Range& r = ranges[i][k];
      if (k == 0)
        std::printf("%-14s %-12s %5.3f %-5s %-22s %8.1f %8.1f\n", p.name.c_str(),
                    pool.skeleton.bones[p.bone].name.c_str(), p.cut, avatar::planeSetName(p.set()),
                    r.name.c_str(), r.lo, r.hi);
      else
        std::printf("%-14s %-12s %5s %-5s %-22s %8.1f %8.1f\n", "", "", "", "", r.name.c_str(), r.lo, r.hi);
    }
  }
  bool any_fixed = false;
  for (const auto& r : ranges)
    for (const Range& m : r) any_fixed = any_fixed || m.hi - m.lo < kFixedRangeCm;
  if (any_fixed) {
    std::printf("no range (no member changes it, so it stays the base figurine's):");
    for (std::size_t i = 0; i < pool.planes.size(); ++i)
      for (const Range& m : ranges[i])
        if (m.hi - m.lo < kFixedRangeCm) std::printf(" %s (%s)", m.name.c_str(), pool.planes[i].name.c_str());
    std::printf("\n");
  }
  if (!pool.vertical.empty()) {
    std::printf("\n%-22s %-16s %-16s %10s\n", "vertical measurement", "from", "to", pool.members[pool.base_member].name.c_str());
    for (const avatar::VerticalMeasure& v : pool.vertical)
      std::printf("%-22s %-16s %-16s %10.1f\n", v.measurement.c_str(), pool.landmarks[v.from].name.c_str(),
                  v.to < 0 ? "(floor)" : pool.landmarks[v.to].name.c_str(),
                  100.0 * pool.verticalValue(v, pool.members[pool.base_member].positions));
  }
  return 0;
}

}  // namespace figurine::app
