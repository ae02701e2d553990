// Arguments shared by the mesh requests: integer arrays (vertex counts, indices, tag arguments),
// index range checks, and the per-vertex primitive variables (N, Cs, Os, st, s, t) that the
// shading pipeline does not interpolate yet, which are size-checked and then warned once.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "parser_state.h"
#include "request.h"

namespace reyes::rib {

// "3 faces", "1 face"; `many` for an irregular plural.
std::string plural(size_t n, const std::string& one, const std::string& many = "");

// An array of integers (a bare number counts as an array of one), each at least `min`.
std::vector<int> read_integers(const Request& r, ArgReader& a, const char* what, int min);

size_t sum_of(const std::vector<int>& counts);

// How many items each storage class of a primitive variable holds.
struct ClassSizes {
  size_t uniform = 1;      // faces
  size_t vertex = 0;       // points ("varying" and "vertex")
  size_t facevarying = 0;  // face corners
};

// Checks each ignored variable's size against its storage class, then warns once per request
// kind and variable that it is not applied.
void ignore_variables(Parser& p, const Request& r, const std::vector<Param>& params,
                      const ClassSizes& sizes);

// Fails at `at` when an index is not below `points`.
void check_indices(const Request& r, const Value& at, const std::vector<int>& ids, size_t points);

}  // namespace reyes::rib
