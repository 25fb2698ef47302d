// libFuzzer target: the journal and recording reader (sim/scene/recording_file.h) on any bytes.
// It either refuses the start with an error or reads whole records up to a tail it reports, and
// what it read ends where it says.
#include "dextwin/sim/scene/recording_file.h"

#include <cstdint>
#include <cstdlib>
#include <string_view>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  auto reader = dextwin::sim::RecordingReader::open(bytes);
  if (!reader) return 0;
  std::size_t batches = 0;
  while (reader->next()) ++batches;
  // Invariants a recovery relies on: the valid part lies in the file, a tail is reported
  // exactly when the valid part ends before the file does.
  if (reader->validBytes() > size) std::abort();
  if (reader->droppedTail().empty() != (reader->validBytes() == size)) std::abort();
  if (reader->batchesRead() != batches) std::abort();
  return 0;
}
