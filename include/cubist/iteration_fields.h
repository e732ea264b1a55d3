// The fields of an IterationRecord by name, in the order every report lists them: one table for
// the JSON of --stats, the CSV of --log, the Python module's history dicts and whatever else
// writes them, so that a field added to the record is added here once and appears everywhere.
#pragma once

#include <span>

#include "cubist/options.h"

namespace cubist {

struct IterationField {
  enum class Kind { integer, real, boolean };
  const char* name;
  Kind kind;
  const char* csv_format;  // printf format of the value in the CSV (integers and booleans: %d)
  double (*value)(const IterationRecord&);  // integers and booleans exactly; NaN: none (energy_change at first)
};

std::span<const IterationField> iteration_fields();

}  // namespace cubist
