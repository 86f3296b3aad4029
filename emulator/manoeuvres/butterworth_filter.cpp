#include "emulator/manoeuvres/butterworth_filter.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <numbers>
#include <stdexcept>

#include "emulator/portable_math.hpp"

namespace hilemu::emulator::manoeuvres {

namespace {

// One pass of a section over `signal` in place (transposed direct form II), its state started where
// a constant input equal to the first sample leaves it (every section has unit gain at DC).
void run_section(const SecondOrderSection& s, std::vector<double>& signal) {
  if (signal.empty()) return;
  const double first = signal.front();
  double z2 = (s.b2 - s.a2) * first;
  double z1 = (s.b1 - s.a1) * first + z2;
  for (double& value : signal) {
    const double x = value;
    const double y = s.b0 * x + z1;
    z1 = s.b1 * x - s.a1 * y + z2;
    z2 = s.b2 * x - s.a2 * y;
    value = y;
  }
}

}  // namespace

ButterworthFilter::ButterworthFilter(int order, double cutoff, double sample_rate)
    : order_(order), cutoff_(cutoff), sample_rate_(sample_rate) {
  if (order < 1 || order > 10) throw std::invalid_argument("Butterworth filter: order must be within 1..10");
  if (!(sample_rate > 0.0) || !(cutoff > 0.0) || !(cutoff < 0.5 * sample_rate)) {
    throw std::invalid_argument("Butterworth filter: the cutoff must lie between 0 and half the sample rate");
  }
  // Analog prototype poles s_k = exp(j pi (2k + n + 1) / (2n)); a conjugate pair gives the section
  // w^2 / (s^2 + 2 zeta w s + w^2) with zeta = sin(pi (2k + 1) / (2n)). The bilinear transform
  // s = (1 - 1/z)/(1 + 1/z) (sample-rate factor folded into the pre-warped w = tan(pi fc / fs)) maps it to
  // numerator w^2 (1 + 1/z)^2 and denominator (1 + 2 zeta w + w^2) + (2 w^2 - 2)/z + (1 - 2 zeta w + w^2)/z^2.
  const double w = portable::tan(std::numbers::pi * cutoff / sample_rate);
  for (int k = 0; k < order / 2; ++k) {
    const double zeta = portable::sin(std::numbers::pi * (2.0 * k + 1.0) / (2.0 * order));
    const double a0 = 1.0 + 2.0 * zeta * w + w * w;
    SecondOrderSection section;
    section.b0 = w * w / a0;
    section.b1 = 2.0 * w * w / a0;
    section.b2 = w * w / a0;
    section.a1 = (2.0 * w * w - 2.0) / a0;
    section.a2 = (1.0 - 2.0 * zeta * w + w * w) / a0;
    sections_.push_back(section);
  }
  if (order % 2 == 1) {
    // The real pole s = -1: w / (s + w) -> w (1 + 1/z) / ((1 + w) + (w - 1)/z).
    SecondOrderSection section;
    section.b0 = w / (1.0 + w);
    section.b1 = w / (1.0 + w);
    section.a1 = (w - 1.0) / (1.0 + w);
    sections_.push_back(section);
  }
}

double ButterworthFilter::magnitude(double frequency) const {
  const std::complex<double> z_inverse = std::polar(1.0, -2.0 * std::numbers::pi * frequency / sample_rate_);
  std::complex<double> response = 1.0;
  for (const SecondOrderSection& s : sections_) {
    const std::complex<double> numerator = s.b0 + z_inverse * (s.b1 + z_inverse * s.b2);
    const std::complex<double> denominator = 1.0 + z_inverse * (s.a1 + z_inverse * s.a2);
    response *= numerator / denominator;
  }
  return std::abs(response);
}

std::vector<double> ButterworthFilter::filter(std::span<const double> signal) const {
  std::vector<double> output(signal.begin(), signal.end());
  for (const SecondOrderSection& section : sections_) run_section(section, output);
  return output;
}

std::vector<double> ButterworthFilter::filter_zero_phase(std::span<const double> signal) const {
  const std::size_t n = signal.size();
  if (n < 2) return {signal.begin(), signal.end()};
  const auto wanted = static_cast<std::size_t>(std::ceil(3.0 * sample_rate_ / cutoff_));
  const std::size_t pad = std::min(wanted, n - 1);
  // Odd reflection about the end points: x[-k] = 2 x[0] - x[k], x[n-1+k] = 2 x[n-1] - x[n-1-k].
  std::vector<double> extended;
  extended.reserve(n + 2 * pad);
  for (std::size_t k = pad; k >= 1; --k) extended.push_back(2.0 * signal[0] - signal[k]);
  extended.insert(extended.end(), signal.begin(), signal.end());
  for (std::size_t k = 1; k <= pad; ++k) extended.push_back(2.0 * signal[n - 1] - signal[n - 1 - k]);
  for (const SecondOrderSection& section : sections_) run_section(section, extended);
  std::reverse(extended.begin(), extended.end());
  for (const SecondOrderSection& section : sections_) run_section(section, extended);
  std::reverse(extended.begin(), extended.end());
  return {extended.begin() + static_cast<std::ptrdiff_t>(pad), extended.begin() + static_cast<std::ptrdiff_t>(pad + n)};
}

}  // namespace hilemu::emulator::manoeuvres
