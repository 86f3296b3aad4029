#pragma once
// The exit summary of `hilemu run` (hil/summary.hpp), built once from the session and the live
// result; the command adds its own sections (the recording) and renders it as text and JSON.

#include "hil/live/live_runner.hpp"
#include "hil/session.hpp"
#include "hil/summary.hpp"

namespace hilemu::hil {

Summary run_summary(const Session& session, const LiveResult& result);

}  // namespace hilemu::hil
