/// @file fuzz_table.cpp
/// libFuzzer target: any bytes as a table, through load_table_from_memory and view_table, and
/// the planner on what loads (table_oracle.hpp). Most mutations fail the CRC-32 here;
/// fuzz_table_resealed.cpp recomputes it to reach the checks behind it.
#include <cstddef>
#include <cstdint>

#include "table_oracle.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  spfuzz::check_table_bytes(data, size);
  return 0;
}
