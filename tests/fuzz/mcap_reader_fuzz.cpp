// fuzz_mcap_reader: the MCAP reader (record/mcap_reader.hpp) on damaged files. Input: the bytes of a file,
// written to a memfd and opened by its /proc/self/fd/N path (the reader reads from a path).
// Each input is read with the default options (summary used, CRCs verified), then again with CRC checks off
// (so the fuzzer reaches the record structure behind a CRC it cannot forge) and the summary used or not
// (by the input's length parity).
// Properties (beyond no crash / hang / leak / sanitizer report): the constructor throws only McapError;
// ReadAll never throws, returns the number of messages it delivered, delivers only messages of channels it
// knows, and a second ReadAll delivers nothing; an intact() file has no errors.
#include <cstdint>
#include <cstring>
#include <optional>
#include <string>

#include "record/mcap_reader.hpp"
#include "tests/fuzz/fuzz_common.hpp"

namespace {

using namespace locomanip::record;

void ReadOnce(const std::string& path, ReaderOptions options) {
  std::optional<McapReader> reader;
  try {
    reader.emplace(path, options);
  } catch (const McapError& e) {
    FUZZ_CHECK(std::strlen(e.what()) > 0, "McapError without a message");
    return;
  }
  uint64_t calls = 0;
  uint64_t checksum = 0;
  const uint64_t delivered = reader->ReadAll([&](const MessageView& m) {
    ++calls;
    FUZZ_CHECK(reader->channels().count(m.channel_id) == 1, "message on unknown channel %u",
               static_cast<unsigned>(m.channel_id));
    for (char c : m.data) checksum += static_cast<unsigned char>(c);  // every byte must be readable
  });
  FUZZ_CHECK(delivered == calls, "ReadAll returned %llu, delivered %llu", static_cast<unsigned long long>(delivered),
             static_cast<unsigned long long>(calls));
  FUZZ_CHECK(reader->ReadAll([](const MessageView&) {}) == 0, "second ReadAll delivered messages");
  if (reader->intact()) FUZZ_CHECK(reader->errors().empty(), "intact() with errors");
  for (const std::string& e : reader->errors()) FUZZ_CHECK(!e.empty(), "empty error text");
  (void)checksum;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static locomanip::fuzz::MemFile file("fuzz_mcap");
  file.Write(data, size);
  ReadOnce(file.path(), ReaderOptions{});
  ReadOnce(file.path(), ReaderOptions{/*verify_crcs=*/false, /*use_summary=*/(size & 1) == 0});
  return 0;
}
