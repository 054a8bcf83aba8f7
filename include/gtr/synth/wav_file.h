// WAV files through libsndfile. Writes go to a temporary name beside the target and are renamed
// into place, so a failed or interrupted write never leaves a half-written file under the final name.
#pragma once

#include <cstddef>
#include <span>
#include <string>
#include <vector>

typedef struct sf_private_tag SNDFILE;

namespace gtr::synth {

struct AudioData {
  std::vector<float> samples;  // interleaved
  int channels = 1;
  double sample_rate = 48000.0;
};

// Throws gtr::InputError naming the path on failure.
void write_wav(const std::string& path, const std::vector<float>& mono, double sample_rate);

// A mono 16-bit WAV written a block at a time (the same bytes write_wav writes for the same samples):
// the constructor creates the temporary beside `path` (registered for the signal handler), write()
// appends, commit() closes it and renames it onto `path`. Destroyed without commit() (an exception,
// a failed write) it removes the temporary. Every failure throws gtr::InputError naming `path`.
class WavWriter {
 public:
  WavWriter(std::string path, double sample_rate);
  ~WavWriter();
  WavWriter(const WavWriter&) = delete;
  WavWriter& operator=(const WavWriter&) = delete;

  void write(std::span<const float> mono);
  void commit();
  std::size_t frames_written() const { return frames_; }

 private:
  void discard();
  std::string path_, tmp_;
  SNDFILE* file_ = nullptr;
  std::size_t frames_ = 0;
};
AudioData read_audio(const std::string& path);

}  // namespace gtr::synth
