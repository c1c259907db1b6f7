// The person options shared by the commands that start from a person (figurine fill, build,
// tryon): --sex --age --size --chart --set NAME=VALUE... --method, turned into the 36 completed
// measurements (avatar::fillMeasurements).
#pragma once

#include <string>
#include <vector>

#include "args.hpp"
#include "avatar/measurement_model.hpp"

namespace figurine::app {

/// The value options and repeatable options that parsePerson reads (add them to an ArgSpec).
std::vector<std::string> personValueOptions();   ///< sex, age, size, chart, method
std::vector<std::string> personMultiOptions();   ///< set

/// A completed person and how it was described.
struct Person {
  avatar::FilledMeasurements filled;
  std::string description;  ///< e.g. "female, size 38 (default chart), the default person"
  std::string size_text;    ///< e.g. "size 38 (default chart), the default person"; "no size"
};

/// Reads the person options from `args` and completes the measurements. Without --size and
/// --set the default person is used (women's 38, men's 50). Errors name the option and value;
/// errors of avatar::fillMeasurements keep their code (kInternal/kNumerical are not bad input).
core::Result<Person> parsePerson(const Args& args);

}  // namespace figurine::app
