// Importer for MakeHuman's CC0 hm08 assets (../shared/data/makehuman layout): builds a pool from
// the base mesh's body, the young-adult universal weight/muscle targets, the game_engine
// skeleton and the default skin weights. Planes, areas and landmarks come from our own rules.
#pragma once

#include <filesystem>

#include "avatar/pool.hpp"
#include "core/status.hpp"

namespace figurine::avatar {

/// What to import.
struct MakehumanImportOptions {
  std::filesystem::path dir;  ///< folder with data/3dobjs/base.obj, data/targets, assets/base/rigs
  Sex sex = Sex::kFemale;
};

/// Imports a pool: members `thin` (min weight), `average`, `thick` (max weight) and `muscular`
/// (max muscle) when it widens some plane's range. Errors name the missing or malformed file.
core::Result<Pool> importMakehuman(const MakehumanImportOptions& options);

}  // namespace figurine::avatar
