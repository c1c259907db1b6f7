// Building the default size chart (assets/size_charts/default.json) from public sizing facts
// and the statistical model, and the C++ text that embeds a chart into the library. Used by
// tools/fit_measurements and by the test that checks the committed files are up to date.
#pragma once

#include <string>
#include <string_view>

#include "avatar/measurement_tables.hpp"

namespace figurine::avatar {

/// The default chart's JSON: women EU 32–54 and XS–3XL, men EU 42–62 and XS–3XL. Chest/bust
/// girth and the women's body height come from public sizing facts (sources named in the file);
/// the other measurements are the statistical model's conditional medians given those.
std::string generateDefaultSizeChartJson(const MeasurementTables& tables);

/// The C++ source (a raw string literal) that embeds `json` (avatar/src/size_chart_default.inc).
std::string embedSizeChartJson(std::string_view json);

}  // namespace figurine::avatar
