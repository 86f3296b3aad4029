#pragma once
// The end of a live scenario as the tests check it: after a run's last step the session holds its last
// commands for the pause between runs (while the run is analysed off the loop's thread), exactly that
// many ticks, and only then is the scenario over. Shared by the live scenario and live road tests.

#include <cmath>
#include <cstdint>
#include <string>

#include <gtest/gtest.h>

#include "hil/session.hpp"
#include "hil/session_setup.hpp"

namespace hilemu::hil::testing {

// Ticks `session` through the pause from tick `tick` on (advancing it); `name` labels the failures.
inline void expect_pause_then_end(Session& session, std::uint64_t& tick, const SetupOptions& options,
                                  const std::string& name) {
  const auto pause = static_cast<std::uint64_t>(std::llround(options.between_runs / options.step));
  ASSERT_GT(pause, 0U) << "the default pause";
  for (std::uint64_t held = 0; held < pause; ++held) {
    ASSERT_FALSE(session.manoeuvre_finished()) << name << ": ended " << held << " ticks into the pause";
    session.tick(tick++, {});
  }
  EXPECT_TRUE(session.manoeuvre_finished()) << name << ": the scenario ends with its pause";
}

}  // namespace hilemu::hil::testing
