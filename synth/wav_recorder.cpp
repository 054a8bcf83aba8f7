#include "gtr/synth/wav_recorder.h"

#include <sndfile.h>

#include <algorithm>
#include <cstdio>

#include "gtr/core/atomic_file.h"
#include "gtr/core/error.h"

namespace gtr::synth {

WavRecorder::WavRecorder(const std::string& path, const SynthConfig& config)
    : path_(path), temp_(temporary_name_for(path)), synth_(config), block_(1024) {
  SF_INFO info{};
  info.samplerate = static_cast<int>(config.sample_rate);
  info.channels = 1;
  info.format = SF_FORMAT_WAV | SF_FORMAT_PCM_24;
  register_temporary(temp_);
  file_ = sf_open(temp_.c_str(), SFM_WRITE, &info);
  if (!file_) {
    unregister_temporary(temp_);
    throw InputError(path + ": cannot write the recording (" + sf_strerror(nullptr) + ")");
  }
  sf_command(file_, SFC_SET_UPDATE_HEADER_AUTO, nullptr, SF_TRUE);
  sf_command(file_, SFC_SET_CLIPPING, nullptr, SF_TRUE);
}

WavRecorder::~WavRecorder() {
  if (file_) {
    sf_close(file_);
    std::remove(temp_.c_str());
    unregister_temporary(temp_);
  }
}

void WavRecorder::advance_to(std::uint64_t frame) {
  while (synth_.frame() < frame) {
    const std::size_t n = static_cast<std::size_t>(std::min<std::uint64_t>(block_.size(), frame - synth_.frame()));
    const std::size_t used = synth_.render(block_.data(), n, pending_);
    pending_.erase(pending_.begin(), pending_.begin() + static_cast<std::ptrdiff_t>(used));
    if (sf_writef_float(file_, block_.data(), static_cast<sf_count_t>(n)) != static_cast<sf_count_t>(n))
      throw InputError(path_ + ": writing the recording failed (" + sf_strerror(file_) + ")");
    frames_ += n;
  }
}

void WavRecorder::finish() {
  if (sf_close(file_) != 0) throw InputError(path_ + ": closing the recording failed");
  file_ = nullptr;
  if (std::rename(temp_.c_str(), path_.c_str()) != 0) {
    std::remove(temp_.c_str());
    unregister_temporary(temp_);
    throw InputError(path_ + ": cannot rename the recording into place");
  }
  unregister_temporary(temp_);
}

}  // namespace gtr::synth
