// WAV files through libsndfile. Writes go to a temporary name beside the target and are renamed
// into place, so a failed or interrupted write never leaves a half-written file under the final name.
#pragma once

#include <string>
#include <vector>

namespace gtr::synth {

struct AudioData {
  std::vector<float> samples;  // interleaved
  int channels = 1;
  double sample_rate = 48000.0;
};

// Throws gtr::InputError naming the path on failure.
void write_wav(const std::string& path, const std::vector<float>& mono, double sample_rate);
AudioData read_audio(const std::string& path);

}  // namespace gtr::synth
