// One line of frames.jsonl through parse_frame_entry, as RecordingReader reads
// each line. Bad input must end in an InputError naming the file and the line.
#include "probeless/recording.hpp"

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string line(reinterpret_cast<const char*>(data), size);
  if (line.find('\n') != std::string::npos) return 0;  // the reader splits the file into lines first
  try {
    const probeless::FrameEntry e = probeless::parse_frame_entry(line, "frames.jsonl", 7);
    // Accepted paths stay inside the recording directory.
    for (const std::string* p : {&e.left, &e.right}) {
      const std::filesystem::path path(*p);
      if (p->empty() || path.is_absolute()) __builtin_trap();
      for (const auto& part : path)
        if (part == "..") __builtin_trap();
    }
  } catch (const probeless::InputError& e) {
    if (e.file() != "frames.jsonl" || e.line() != 7) __builtin_trap();
  }
  return 0;
}
