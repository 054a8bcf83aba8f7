#include "gtr/synth/wav_file.h"

#include <sndfile.h>

#include <cstdio>
#include <filesystem>
#include <system_error>

#include "gtr/core/atomic_file.h"
#include "gtr/core/error.h"

namespace gtr::synth {

void write_wav(const std::string& path, const std::vector<float>& mono, double sample_rate) {
  const std::filesystem::path parent = std::filesystem::path(path).parent_path();
  if (!parent.empty() && !std::filesystem::is_directory(parent))
    throw InputError(path + ": cannot write: folder '" + parent.string() + "' does not exist");
  const std::string tmp = temporary_name_for(path);
  register_temporary(tmp);
  SF_INFO info{};
  info.samplerate = static_cast<int>(sample_rate);
  info.channels = 1;
  info.format = SF_FORMAT_WAV | SF_FORMAT_PCM_16;
  SNDFILE* f = sf_open(tmp.c_str(), SFM_WRITE, &info);
  if (!f) {
    unregister_temporary(tmp);
    throw InputError(path + ": cannot write: " + sf_strerror(nullptr));
  }
  sf_command(f, SFC_SET_CLIPPING, nullptr, SF_TRUE);
  const auto n = static_cast<sf_count_t>(mono.size());
  const sf_count_t written = sf_writef_float(f, mono.data(), n);
  const int close_error = sf_close(f);
  if (written != n || close_error != 0) {
    std::remove(tmp.c_str());
    unregister_temporary(tmp);
    throw InputError(path + ": write failed (disk full?)");
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  unregister_temporary(tmp);
  if (ec) {
    std::remove(tmp.c_str());
    throw InputError(path + ": cannot write: " + ec.message());
  }
}

AudioData read_audio(const std::string& path) {
  SF_INFO info{};
  SNDFILE* f = sf_open(path.c_str(), SFM_READ, &info);
  if (!f) throw InputError(path + ": cannot read audio: " + sf_strerror(nullptr));
  AudioData data;
  data.channels = info.channels;
  data.sample_rate = info.samplerate;
  data.samples.resize(static_cast<std::size_t>(info.frames) * static_cast<std::size_t>(info.channels));
  sf_readf_float(f, data.samples.data(), info.frames);
  sf_close(f);
  return data;
}

}  // namespace gtr::synth
