// Writes the synthetic test table (table_writer.hpp) to argv[1].
#include <cstdio>

#include "table_writer.hpp"

int main(int argc, char** argv) {
  if (argc < 2) return 2;
  const auto bytes = sptest::write_table(sptest::synthetic_spec(3, 50, {2 * 50 + 49}));
  std::FILE* f = std::fopen(argv[1], "wb");
  if (f == nullptr) return 1;
  const bool ok = std::fwrite(bytes.data(), 1, bytes.size(), f) == bytes.size();
  return std::fclose(f) == 0 && ok ? 0 : 1;
}
