// Consistency of a dump's records with each other, checked by read_dump after every file's own
// header and checksum: what a checksum cannot see (a file written by a broken writer, or files
// from two different renders put side by side).
#pragma once

#include <string>

#include "reyes/frame/stage_data.h"

namespace reyes::dump_detail {

// Throws DumpError naming `dir` and the first inconsistency: leaves out of canonical order; a
// grid whose leaf does not exist, is not diced, has another prim id or dice rate, or comes out
// of leaf order; a diced leaf without its grid; a sample whose winner is not a micropolygon of
// the dump, or whose key and winner disagree about whether it is covered.
void validate_records(const StageData& data, const std::string& dir);

}  // namespace reyes::dump_detail
