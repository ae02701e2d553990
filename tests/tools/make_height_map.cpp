// Writes fixtures/plateau_height.exr (one channel "Y", 64x64 float) from its formula in
// tests/support/height_map_fixture.h. Build and run: ninja make_height_map &&
// ./tests/make_height_map ../fixtures/plateau_height.exr
#include <cstdio>

#include "height_map_fixture.h"
#include "reyes/io/image_io.h"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: make_height_map OUT.exr\n");
    return 2;
  }
  const int n = reyes::test::kPlateauMapSize;
  reyes::Image img(n, n, {"Y"});
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) img.at(i, j, 0) = reyes::test::plateau_texel(i, j);
  img.metadata["reyes:provenance"] =
      "tests/tools/make_height_map.cpp: plateau_height (tests/support/height_map_fixture.h)";
  reyes::write_exr(argv[1], img);
  return 0;
}
