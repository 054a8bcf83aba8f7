// The MusicXML reader on arbitrary text: it may refuse it with an InputError, nothing else.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "gtr/core/error.h"
#include "gtr/tabs/musicxml.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    gtr::Score s =
        gtr::tabs::read_musicxml(std::string_view(reinterpret_cast<const char*>(data), size), "fuzz.musicxml");
    for (const gtr::Note& n : s.notes)
      if (!(n.duration_s >= 0.0) || n.pitch < 0 || n.pitch > 127) __builtin_trap();
  } catch (const gtr::InputError&) {
  }
  return 0;
}
