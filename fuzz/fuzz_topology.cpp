// libFuzzer target: the topology reader, resolve_topology, under the readers' contract
// (tests/support/model_contract.hpp, docs/fuzzing.md).
#include "support/model_contract.hpp"

#include <cstddef>
#include <cstdint>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  if (!mbgen::testing::reader_contract_problem(text, mbgen::resolve_topology).empty())
    __builtin_trap();
  return 0;
}
