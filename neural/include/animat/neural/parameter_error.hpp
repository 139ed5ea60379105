#pragma once
// A parameter struct that fails validation names the offending field as data, relative to the
// struct it was given (e.g. "trunk.widths_m[3]"), so the layer above can map it to its own name
// for the field (scenes maps struct fields to scene keys in one table) instead of parsing text.
// engine/ has the same struct: neural and engine may not include each other and share no module below
// them (docs/architecture.md), so each owns its copy and scenes reads both alike.
#include <stdexcept>
#include <string>

namespace animat::neural {

struct ParameterError : std::invalid_argument {
  // owner: the struct validated ("body", "medium", ...); field: the member path inside it, with
  // an index for an array element; problem: what is wrong and what is allowed, e.g.
  // "= -1 is out of range (allowed: finite, >= 0)". what() is "owner: field problem".
  ParameterError(std::string owner_name, std::string field_name, std::string problem_text)
      : std::invalid_argument(owner_name + ": " + field_name + " " + problem_text),
        owner(std::move(owner_name)),
        field(std::move(field_name)),
        problem(std::move(problem_text)) {}
  std::string owner;
  std::string field;
  std::string problem;
};

}  // namespace animat::neural
