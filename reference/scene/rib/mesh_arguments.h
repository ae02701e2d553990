// Arguments shared by the mesh requests: integer arrays (vertex counts, indices, tag arguments),
// index range checks, and the primitive variables: Cs, N and st (or s and t) read with their
// storage class for Shade (reyes/core/primitive_variables.h), Os size-checked and warned once
// (only opaque surfaces are rendered).
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "parser_state.h"
#include "request.h"
#include "reyes/core/vec.h"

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

enum class StorageClass { kConstant, kUniform, kVarying, kVertex, kFaceVarying };

// One primitive variable as given: `width` numbers per item of its storage class.
struct MeshVariable {
  bool given = false;
  StorageClass storage = StorageClass::kVarying;
  int width = 3;
  std::vector<double> values;
  // Item i as a point (a 2-wide variable (st) as (s, t, 0)).
  Vec3<double> item(size_t i) const;
  // The value at one corner of a face: the face's index, the corner's index among all the
  // mesh's face corners (facevarying) and its vertex (varying, vertex).
  Vec3<double> at(size_t face, size_t corner, size_t vertex) const;
};

// The variables that reach Shade. `st` holds "st", or "s" and "t" together (two 1-wide
// variables of one storage class combined).
struct MeshVariables {
  MeshVariable Cs, N, st;
  uint32_t mask() const;  // VariableMask of the given ones
  bool any() const { return mask() != 0; }
};

// Reads Cs, N and st (or s and t), checking each one's size against its storage class; checks
// Os's size and warns once that it is ignored. An s without a t (or the reverse, or the two of
// different classes) is warned and ignored.
MeshVariables read_variables(Parser& p, const Request& r, const std::vector<Param>& params,
                             const ClassSizes& sizes);

// Fails at `at` when an index is not below `points`.
void check_indices(const Request& r, const Value& at, const std::vector<int>& ids, size_t points);

}  // namespace reyes::rib
