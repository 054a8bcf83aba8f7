#include "gtr/synth/wav_file.h"

#include <sndfile.h>

#include <cstdio>
#include <filesystem>
#include <system_error>
#include <utility>

#include "gtr/core/atomic_file.h"
#include "gtr/core/error.h"

namespace gtr::synth {

WavWriter::WavWriter(std::string path, double sample_rate) : path_(std::move(path)) {
  const std::filesystem::path parent = std::filesystem::path(path_).parent_path();
  if (!parent.empty() && !std::filesystem::is_directory(parent))
    throw InputError(path_ + ": cannot write: folder '" + parent.string() + "' does not exist");
  tmp_ = temporary_name_for(path_);
  register_temporary(tmp_);
  SF_INFO info{};
  info.samplerate = static_cast<int>(sample_rate);
  info.channels = 1;
  info.format = SF_FORMAT_WAV | SF_FORMAT_PCM_16;
  file_ = sf_open(tmp_.c_str(), SFM_WRITE, &info);
  if (!file_) {
    const std::string why = sf_strerror(nullptr);
    std::remove(tmp_.c_str());
    unregister_temporary(tmp_);
    throw InputError(path_ + ": cannot write: " + why);
  }
  sf_command(file_, SFC_SET_CLIPPING, nullptr, SF_TRUE);
}

WavWriter::~WavWriter() { discard(); }

void WavWriter::discard() {
  if (tmp_.empty()) return;
  if (file_) sf_close(file_);
  file_ = nullptr;
  std::remove(tmp_.c_str());
  unregister_temporary(tmp_);
  tmp_.clear();
}

void WavWriter::write(std::span<const float> mono) {
  if (!file_) throw InputError(path_ + ": write after the file was closed");
  const auto n = static_cast<sf_count_t>(mono.size());
  if (sf_writef_float(file_, mono.data(), n) != n) {
    discard();
    throw InputError(path_ + ": write failed (disk full?)");
  }
  frames_ += mono.size();
}

void WavWriter::commit() {
  if (!file_) throw InputError(path_ + ": write after the file was closed");
  const int close_error = sf_close(file_);
  file_ = nullptr;
  if (close_error != 0) {
    discard();
    throw InputError(path_ + ": write failed (disk full?)");
  }
  std::error_code ec;
  std::filesystem::rename(tmp_, path_, ec);
  if (ec) {
    discard();
    throw InputError(path_ + ": cannot write: " + ec.message());
  }
  unregister_temporary(tmp_);
  tmp_.clear();
}

void write_wav(const std::string& path, const std::vector<float>& mono, double sample_rate) {
  WavWriter w(path, sample_rate);
  w.write(mono);
  w.commit();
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
