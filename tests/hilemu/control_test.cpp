// The live control API (hil/control/, docs/control.md) end to end without CAN (label unit): the
// endpoint on a real Unix socket, the session on an in-process bus in real time, commands applied at
// tick boundaries, recorded and replayed. What matters to a test bench: the tick an answer names is
// the tick from which the effect is in the frames sent; a bad command changes nothing; no client can
// take the loop's period (garbage, floods, disconnects, too many clients); a recorded run with
// commands replays to zero differences.

#include <atomic>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <map>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "hil/control/command.hpp"
#include "hil/control/command_channel.hpp"
#include "hil/control/control_client.hpp"
#include "hil/control/control_endpoint.hpp"
#include "hil/live/live_runner.hpp"
#include "hil/replay/recorder.hpp"
#include "hil/replay/recording.hpp"
#include "hil/replay/replay.hpp"
#include "hil/replay/replay_run.hpp"
#include "hil/session_setup.hpp"
#include "tests/support/allocation_counter.hpp"
#include "tests/hilemu/core_support.hpp"
#include "tests/hilemu/replay_support.hpp"
#include "tests/hilemu/silent_bus.hpp"

namespace hilemu::hil {
namespace {

using namespace testing;
using nlohmann::json;
using namespace std::chrono_literals;

constexpr std::uint32_t vehicle_speed_id = 0x230;

// Keeps every tick's sent frames with their tick (tests only: allocates), and the commands' records.
class FrameLog final : public TickObserver {
 public:
  void on_tick(std::uint64_t tick, std::span<const can::TimedFrame>, std::span<const can::TimedFrame> sent,
               const TimingFigures* timing) noexcept override {
    for (const can::TimedFrame& frame : sent) frames.push_back({tick, frame.frame});
    tick_timings.emplace_back(tick, timing != nullptr ? std::optional(*timing) : std::nullopt);
    ticks.store(tick, std::memory_order_relaxed);
  }
  void on_finish(std::uint64_t, std::span<const can::TimedFrame>) noexcept override {}
  void on_command(std::uint64_t tick, std::unique_ptr<std::string>& record) noexcept override {
    records.emplace_back(tick, *record);
  }
  struct Sent {
    std::uint64_t tick;
    Frame frame;
  };
  std::vector<Sent> frames;
  std::vector<std::pair<std::uint64_t, std::string>> records;
  std::vector<std::pair<std::uint64_t, std::optional<TimingFigures>>> tick_timings;  // every tick run
  std::atomic<std::uint64_t> ticks{0};
};

// A live run on an in-process bus with the control endpoint on a socket in a scratch directory; the
// loop runs on its own thread until the tick limit (or a stop command).
class ControlledRun {
 public:
  explicit ControlledRun(const std::string& name, std::uint64_t ticks, TickObserver* observer = nullptr,
                         SetupOptions options = {})
      : directory_(name), setup_(load_setup(options)), session_(setup_.make_session()), channel_(256) {
    control::EndpointOptions endpoint;
    endpoint.socket_path = socket();
    endpoint_ = std::make_unique<control::ControlEndpoint>(endpoint, setup_, channel_);
    LiveOptions live;
    live.tick_limit = ticks;
    live.control = &channel_;
    runner_ = std::make_unique<LiveRunner>(*session_, live, nullptr, observer);
    thread_ = std::thread([this] {
      result_ = runner_->run(bus_);
      finished_ = true;
    });
  }
  ~ControlledRun() { join(); }

  std::filesystem::path socket() const { return directory_.path() / "control.sock"; }
  json call(const std::string& line) const { return json::parse(control::call(socket(), line, 5s)); }
  const LiveResult& join() {
    if (thread_.joinable()) thread_.join();
    endpoint_->close();
    return result_;
  }
  bool finished() const { return finished_; }
  Session& session() { return *session_; }
  const hil::Setup& setup() const { return setup_; }
  control::ControlEndpoint& endpoint() { return *endpoint_; }
  std::uint64_t current_tick() const { return runner_->statistics().summary().ticks; }

 private:
  ScratchDirectory directory_;
  hil::Setup setup_;
  std::unique_ptr<Session> session_;
  control::CommandChannel channel_;
  std::unique_ptr<control::ControlEndpoint> endpoint_;
  std::unique_ptr<LiveRunner> runner_;
  SilentBus bus_;
  LiveResult result_;
  std::atomic<bool> finished_{false};
  std::thread thread_;
};

control::EndpointOptions on_socket(const std::filesystem::path& path) {
  control::EndpointOptions options;
  options.socket_path = path;
  return options;
}
control::EndpointOptions on_tcp(const std::string& address) {
  control::EndpointOptions options;
  options.tcp = address;
  return options;
}

int connect_to(const std::filesystem::path& path) {
  const int fd = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
  sockaddr_un address{};
  address.sun_family = AF_UNIX;
  std::strncpy(address.sun_path, path.c_str(), sizeof address.sun_path - 1);
  if (::connect(fd, reinterpret_cast<const sockaddr*>(&address), sizeof address) != 0) {
    ::close(fd);
    return -1;
  }
  return fd;
}

void send_all(int fd, std::string_view text) {
  while (!text.empty()) {
    const ssize_t sent = ::send(fd, text.data(), text.size(), MSG_NOSIGNAL);
    ASSERT_GT(sent, 0);
    text.remove_prefix(static_cast<std::size_t>(sent));
  }
}

// Reads lines until `count` have come or `timeout` passed.
std::vector<std::string> read_lines(int fd, std::size_t count, std::chrono::milliseconds timeout = 5000ms) {
  std::vector<std::string> lines;
  std::string buffer;
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  timeval poll_interval{0, 50'000};
  ::setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &poll_interval, sizeof poll_interval);
  char chunk[65536];
  while (lines.size() < count && std::chrono::steady_clock::now() < deadline) {
    const ssize_t got = ::recv(fd, chunk, sizeof chunk, 0);
    if (got == 0) break;
    if (got < 0) continue;
    buffer.append(chunk, static_cast<std::size_t>(got));
    for (std::size_t newline; (newline = buffer.find('\n')) != std::string::npos;) {
      lines.push_back(buffer.substr(0, newline));
      buffer.erase(0, newline + 1);
    }
  }
  return lines;
}

std::string parse_error(const std::string& line) {
  const hil::Setup setup = load_setup({});
  std::string id;
  try {
    control::parse_command(line, setup, id);
  } catch (const control::CommandError& error) {
    return error.what();
  }
  return "";
}

TEST(ControlCommands, BadRequestsAreRefusedWithWhatIsWrong) {
  EXPECT_NE(parse_error("{\"command\": \"set_frction\", \"value\": 0.5}").find("did you mean set_friction"),
            std::string::npos);
  EXPECT_NE(parse_error("{\"command\": \"set_friction\", \"value\": 0}").find("outside (0, 2]"), std::string::npos);
  EXPECT_NE(parse_error("{\"command\": \"set_friction\", \"value\": 2.5}").find("outside (0, 2]"), std::string::npos);
  EXPECT_NE(parse_error("{\"command\": \"set_friction\", \"value\": \"high\"}").find("must be a number"),
            std::string::npos);
  EXPECT_NE(parse_error("{\"command\": \"set_friction\", \"value\": 0.5, \"wheel\": [\"FL\"]}")
                .find("unknown argument 'wheel'"),
            std::string::npos);
  EXPECT_NE(
      parse_error("{\"command\": \"set_friction\", \"value\": 0.5, \"wheels\": [\"FL\", \"FL\"]}").find("listed twice"),
      std::string::npos);
  EXPECT_NE(parse_error("{\"command\": \"set_friction\", \"value\": 0.5, \"wheels\": [\"XX\"]}")
                .find("none of FL, FR, RL, RR"),
            std::string::npos);
  EXPECT_NE(parse_error("{\"command\": \"set_wind\", \"velocity_y\": 80}").find("faster than 60"), std::string::npos);
  EXPECT_NE(parse_error("{\"command\": \"scenario.start\", \"name\": \"step_stear\"}").find("did you mean"),
            std::string::npos);
  EXPECT_NE(parse_error("{\"command\": \"scenario.start\", \"name\": \"step_steer\", \"options\": {\"sped\": 80}}")
                .find("scenario.start: options"),
            std::string::npos);
  EXPECT_NE(parse_error("{\"command\": \"marker\"}").find("needs 'text'"), std::string::npos);
  EXPECT_NE(parse_error("{\"command\": \"fault.clear\"}").find("'name'"), std::string::npos);
  EXPECT_NE(parse_error("{\"command\": ").find("not JSON at byte"), std::string::npos);
  EXPECT_NE(parse_error("[1, 2]").find("JSON object"), std::string::npos);
  EXPECT_NE(parse_error("{\"id\": 3}").find("no \"command\""), std::string::npos);
  // What the JSON library takes silently or throws unlocated: a key twice (the last would win, and this
  // read would stop the run) and a number beyond a double (its exception escaped, costing the slot).
  EXPECT_EQ(parse_error("{\"command\": \"status\", \"command\": \"stop\"}"), "the key \"command\" is given twice");
  EXPECT_EQ(parse_error("{\"command\": \"set_wind\", \"velocity_x\": 1, \"velocity_x\": 2}"),
            "the key \"velocity_x\" is given twice");
  EXPECT_EQ(parse_error("{\"command\": \"set_friction\", \"value\": 1e400}"),
            "a number is beyond the range of a double (about 1.8e308)");
  EXPECT_EQ(parse_error("{\"id\": 1e999, \"command\": \"status\"}"),
            "a number is beyond the range of a double (about 1.8e308)");
  EXPECT_EQ(parse_error("{\"command\": \"scenario.start\", \"name\": \"step_steer\", \"options\": {\"a\": 1}, "
                        "\"driver\": \"seed001\", \"x\": {\"a\": 2}}")
                .find("given twice"),
            std::string::npos)
      << "the same key in two objects is no repetition";
  EXPECT_EQ(parse_error("{\"command\": \"set_friction\", \"value\": 0.5, \"wheels\": [\"FL\", \"RL\"]}"), "");
}

TEST(ControlCommands, TheRecordIsTheRequestWithoutItsIdAndReadsAreNotRecorded) {
  const hil::Setup setup = load_setup({});
  std::string id;
  const auto command =
      control::parse_command("{\"id\": \"a7\", \"command\": \"marker\", \"text\": \"lap 2\"}", setup, id);
  EXPECT_EQ(id, "\"a7\"");
  ASSERT_TRUE(command->record);
  EXPECT_EQ(*command->record, "{\"command\":\"marker\",\"text\":\"lap 2\"}");
  EXPECT_FALSE(control::parse_command("{\"command\": \"status\"}", setup, id)->record);
}

// In the session alone: a command applied before tick n is in tick n's frames. Tick 3 is one of
// VEHICLE_SPEED's (10 ms, phase 3): the scenario's start speed is in that very frame.
TEST(ControlCommands, ACommandAppliedBeforeTickNIsInTheFramesOfTickN) {
  const hil::Setup setup = load_setup({});
  auto session = setup.make_session();
  std::string id;
  auto command = control::parse_command(
      "{\"command\": \"scenario.start\", \"name\": \"step_steer\", \"options\": {\"speed\": 72}}", setup, id);
  for (std::uint64_t tick = 0; tick < 1003; ++tick) session->tick(tick, {});
  control::apply_command(*session, *command, 1003);
  ASSERT_TRUE(command->ok);
  EXPECT_EQ(command->tick, 1003U);
  const std::vector<Frame> frames = frames_with_id(frames_of(session->tick(1003, {})), vehicle_speed_id);
  ASSERT_EQ(frames.size(), 1U);
  EXPECT_NEAR(decoded(frames[0], "VEHICLE_SPEED", "VehicleSpeed"), 72.0, 0.5);
}

// The loop's side of every command but the scenario ones (which build a series, documented) is
// allocation-free: applying, answering, handing the record to the recorder, waking the endpoint.
TEST(ControlCommands, TheLoopAppliesAndAnswersWithoutAllocating) {
  ScratchDirectory directory("control-allocation");
  const hil::Setup setup = load_setup({});
  auto session = setup.make_session();
  RecorderOptions record;
  record.directory = directory.path() / "run";
  Recorder recorder(record, make_recording_config(setup, {"vcan0"}));
  control::CommandChannel channel(64);
  std::string id;
  for (const char* line :
       {"{\"command\": \"set_friction\", \"value\": 0.3}", "{\"command\": \"set_wind\", \"velocity_y\": 5}",
        "{\"command\": \"marker\", \"text\": \"here\"}", "{\"command\": \"status\"}", "{\"command\": \"state\"}",
        "{\"command\": \"scenario.stop\"}", "{\"command\": \"fault.clear\", \"all\": true}",
        "{\"command\": \"set_friction\", \"clear\": true}"}) {
    auto command = control::parse_command(line, setup, id);
    ASSERT_TRUE(channel.submit(command)) << line;
  }
  for (std::uint64_t tick = 0; tick < 10; ++tick) session->tick(tick, {});
  std::size_t allocations = 0;
  {
    test_support::AllocationCounter counter;
    channel.before_tick(*session, 10, &recorder);
    session->tick(10, {});
    channel.after_tick(*session, 10);
    allocations = counter.allocations();
  }
  EXPECT_EQ(allocations, 0U);
  std::size_t answers = 0;
  while (auto answer = channel.take_answer()) {
    ++answers;
    EXPECT_EQ(answer->tick, 10U);
  }
  EXPECT_EQ(answers, 8U);
  EXPECT_EQ(channel.commands_applied(), 5U) << "friction, wind, marker, fault.clear (none to clear), clear";
  EXPECT_EQ(channel.commands_refused(), 1U) << "no scenario to stop";
  EXPECT_EQ(recorder.stop("duration").commands, 5U);
}

TEST(ControlEndpoint, TheSocketIsTheUsersAloneAndAnyOtherFileInTheWayIsRefused) {
  ScratchDirectory directory("control-socket");
  const hil::Setup setup = load_setup({});
  control::CommandChannel channel;
  const auto path = directory.path() / "control.sock";
  {
    control::ControlEndpoint endpoint(on_socket(path), setup, channel);
    struct stat status {};
    ASSERT_EQ(::stat(path.c_str(), &status), 0);
    EXPECT_TRUE(S_ISSOCK(status.st_mode));
    EXPECT_EQ(status.st_mode & 0777, 0600U) << "other users must not connect";
    EXPECT_THROW(control::ControlEndpoint(on_socket(path), setup, channel), control::ControlError)
        << "a socket someone listens on is not taken over";
  }
  EXPECT_FALSE(std::filesystem::exists(path)) << "removed at the end";
  write_file(path, "precious");
  EXPECT_THROW(control::ControlEndpoint(on_socket(path), setup, channel), control::ControlError);
  EXPECT_EQ(read_file(path), "precious") << "a regular file is never replaced";
  std::filesystem::remove(path);
  // A stale socket (its listener killed) is replaced.
  const int stale = ::socket(AF_UNIX, SOCK_STREAM, 0);
  sockaddr_un address{};
  address.sun_family = AF_UNIX;
  std::strncpy(address.sun_path, path.c_str(), sizeof address.sun_path - 1);
  ASSERT_EQ(::bind(stale, reinterpret_cast<const sockaddr*>(&address), sizeof address), 0);
  ::close(stale);
  EXPECT_NO_THROW(control::ControlEndpoint(on_socket(path), setup, channel));
  // TCP: loopback only unless allowed.
  EXPECT_THROW(control::ControlEndpoint(on_tcp("192.0.2.1:7878"), setup, channel), control::ControlError);
  EXPECT_THROW(control::ControlEndpoint(on_tcp("localhost"), setup, channel), control::ControlError);
  control::ControlEndpoint loopback(on_tcp("127.0.0.1:0"), setup, channel);
  EXPECT_TRUE(loopback.tcp_port().has_value());
}

// The answer's tick is where the effect starts: the VEHICLE_SPEED frames before it carry the old
// speed (0), those from it on the scenario's start speed.
TEST(ControlEndpoint, TheAnswersTickIsTheTickFromWhichTheEffectIsInTheFrames) {
  FrameLog log;
  std::uint64_t tick = 0;
  {
    ControlledRun run("control-tick", 1500, &log);
    std::this_thread::sleep_for(300ms);
    const json answer = run.call(
        "{\"id\": 1, \"command\": \"scenario.start\", \"name\": \"step_steer\", \"options\": {\"speed\": 72}}");
    ASSERT_TRUE(answer.at("ok").get<bool>()) << answer.dump();
    EXPECT_EQ(answer.at("id"), 1);
    tick = answer.at("tick").get<std::uint64_t>();
    const json status = run.call("{\"id\": 2, \"command\": \"status\"}");
    EXPECT_EQ(status.at("scenario").at("name"), "step_steer") << status.dump();
    EXPECT_GE(status.at("tick").get<std::uint64_t>(), tick);
    const json state = run.call("{\"id\": 3, \"command\": \"state\"}");
    EXPECT_GT(state.at("speed").get<double>(), 15.0) << state.dump();
    run.join();
  }
  ASSERT_GT(tick, 100U);
  std::optional<double> before, after;
  for (const FrameLog::Sent& sent : log.frames) {
    if (sent.frame.id != vehicle_speed_id) continue;
    const double speed = decoded(sent.frame, "VEHICLE_SPEED", "VehicleSpeed");
    if (sent.tick < tick) before = speed;
    if (sent.tick >= tick && !after) after = speed;
  }
  ASSERT_TRUE(before && after);
  EXPECT_NEAR(*before, 0.0, 0.1) << "the last frame before the answer's tick";
  EXPECT_NEAR(*after, 72.0, 0.5) << "the first frame from the answer's tick on";
  ASSERT_EQ(log.records.size(), 1U);
  EXPECT_EQ(log.records[0].first, tick);
}

// Bad commands change nothing: the live run's frames are, byte for byte, those of a fresh session
// run through the same ticks (skipped ones too) with the same timing figures and no commands.
TEST(ControlEndpoint, BadCommandsChangeNothing) {
  FrameLog log;
  {
    ControlledRun run("control-bad", 600, &log);
    std::this_thread::sleep_for(100ms);
    for (const char* line :
         {"{\"command\": \"set_friction\", \"value\": 7}", "{\"command\": \"scenario.start\", \"name\": \"nope\"}",
          "{\"command\": \"scenario.stop\"}", "{\"command\": \"scenario.reset\"}",
          "{\"command\": \"fault.inject\", \"fault\": {\"kind\": \"stop\", \"message\": \"YAW_ACEL\"}}",
          "{\"command\": \"fault.inject\", \"fault\": {\"kind\": \"stop\", \"message\": \"YAW_ACCEL\", \"rate\": 3}}",
          "{\"command\": \"fault.clear\", \"name\": \"never-injected\"}",
          "{\"command\": \"set_wind\", \"velocity_x\": \"fast\"}", "not json at all",
          "{\"command\": \"set_friction\", \"value\": 1e400}", "{\"command\": \"status\", \"command\": \"stop\"}"}) {
      const json answer = run.call(line);
      EXPECT_FALSE(answer.at("ok").get<bool>()) << line;
      EXPECT_FALSE(answer.at("error").get<std::string>().empty());
    }
    run.join();
  }
  EXPECT_TRUE(log.records.empty()) << "a refused command is not recorded";
  const hil::Setup fresh_setup = load_setup({});
  auto fresh = fresh_setup.make_session();
  std::vector<FrameLog::Sent> expected;
  for (const auto& [tick, timing] : log.tick_timings) {
    if (timing) fresh->set_timing(*timing);
    for (const can::TimedFrame& frame : fresh->tick(tick, {})) expected.push_back({tick, frame.frame});
  }
  ASSERT_EQ(expected.size(), log.frames.size());
  for (std::size_t index = 0; index < expected.size(); ++index) {
    ASSERT_EQ(expected[index].tick, log.frames[index].tick);
    ASSERT_EQ(expected[index].frame, log.frames[index].frame)
        << "frame " << index << " at tick " << expected[index].tick;
  }
}

// A live fault (docs/faults.md, as in a schedule): stuck VehicleSpeed at 123 km/h from the tick of
// the answer, the frames before it carry the real 0 km/h; status lists it; a bad fault is refused
// with the builder's words (the closest name) and never reaches the session; clear ends it.
TEST(ControlEndpoint, AFaultInjectedLiveActsFromTheAnswersTickAndClearEndsIt) {
  FrameLog log;
  std::uint64_t injected = 0, cleared = 0;
  {
    ControlledRun run("control-faults", 1500, &log);
    std::this_thread::sleep_for(200ms);
    const json bad = run.call(
        "{\"command\": \"fault.inject\", \"fault\": {\"kind\": \"stuck\", \"signal\": \"VEHICLE_SPEED.VehicleSpeeed\", "
        "\"value\": 123}}");
    EXPECT_FALSE(bad.at("ok").get<bool>()) << bad.dump();
    EXPECT_NE(bad.at("error").get<std::string>().find("VehicleSpeed"), std::string::npos) << bad.dump();
    const json answer = run.call(
        "{\"id\": 7, \"command\": \"fault.inject\", \"fault\": {\"name\": \"speed_stuck\", \"kind\": \"stuck\", "
        "\"signal\": \"VEHICLE_SPEED.VehicleSpeed\", \"value\": 123}}");
    ASSERT_TRUE(answer.at("ok").get<bool>()) << answer.dump();
    EXPECT_EQ(answer.at("name"), "speed_stuck");
    injected = answer.at("tick").get<std::uint64_t>();
    const json status = run.call("{\"command\": \"status\"}");
    ASSERT_EQ(status.at("faults").size(), 1U) << status.dump();
    EXPECT_EQ(status.at("faults")[0].at("name"), "speed_stuck");
    std::this_thread::sleep_for(200ms);
    const json clear = run.call("{\"command\": \"fault.clear\", \"name\": \"speed_stuck\"}");
    ASSERT_TRUE(clear.at("ok").get<bool>()) << clear.dump();
    cleared = clear.at("tick").get<std::uint64_t>();
    const json again = run.call("{\"command\": \"fault.clear\", \"name\": \"speed_stuck\"}");
    EXPECT_FALSE(again.at("ok").get<bool>()) << "a fault already cleared: " << again.dump();
    run.join();
  }
  ASSERT_GT(cleared, injected);
  std::size_t before = 0, stuck = 0, after = 0;
  for (const FrameLog::Sent& sent : log.frames) {
    if (sent.frame.id != vehicle_speed_id) continue;
    const double speed = decoded(sent.frame, "VEHICLE_SPEED", "VehicleSpeed");
    if (sent.tick < injected) {
      EXPECT_NEAR(speed, 0.0, 0.1) << "tick " << sent.tick;
      ++before;
    } else if (sent.tick < cleared) {
      EXPECT_NEAR(speed, 123.0, 0.01) << "tick " << sent.tick;
      ++stuck;
    } else {
      EXPECT_NEAR(speed, 0.0, 0.1) << "tick " << sent.tick;
      ++after;
    }
  }
  EXPECT_GT(before, 0U);
  EXPECT_GT(stuck, 0U);
  EXPECT_GT(after, 0U);
  EXPECT_EQ(log.records.size(), 2U) << "inject and clear are recorded; the refused ones are not";
}

// 1 MB without a newline: one error answer at the line limit, the rest discarded up to the next
// newline, after which the same connection works again; the loop ran every tick on time.
TEST(ControlEndpoint, OneMegabyteOfGarbageGetsOneErrorAndTheConnectionResynchronises) {
  ControlledRun run("control-garbage", 1500);
  std::this_thread::sleep_for(100ms);
  const int fd = connect_to(run.socket());
  ASSERT_GE(fd, 0);
  const std::string garbage(1 << 20, 'x');
  send_all(fd, garbage);
  send_all(fd, "\n{\"id\": 9, \"command\": \"status\"}\n");
  const std::vector<std::string> lines = read_lines(fd, 2);
  ::close(fd);
  ASSERT_EQ(lines.size(), 2U);
  EXPECT_NE(lines[0].find("line longer than 65536 bytes"), std::string::npos) << lines[0];
  const json status = json::parse(lines[1]);
  EXPECT_TRUE(status.at("ok").get<bool>());
  EXPECT_EQ(status.at("id"), 9);
  const LiveResult& result = run.join();
  EXPECT_EQ(result.loop.reason, realtime::StopReason::tick_limit_reached);
  // The loop never waits for the endpoint: its own work per tick stays within the 1 ms period on 90 %
  // of the ticks (a wall-time p99 also counts preemption by the test's own threads: see the flood test).
  EXPECT_LT(result.timing.compute_time.p90, 1'000'000U) << "ns: within the period";
}

// A client gone with commands in flight and one that sends half a line: the run goes on, the next
// client is served, and the commands that reached the loop applied.
TEST(ControlEndpoint, AClientThatDisconnectsMidCommandCostsNothing) {
  FrameLog log;
  ControlledRun run("control-disconnect", 1200, &log);
  std::this_thread::sleep_for(100ms);
  for (int client = 0; client < 20; ++client) {
    const int fd = connect_to(run.socket());
    ASSERT_GE(fd, 0);
    send_all(fd, "{\"command\": \"marker\", \"text\": \"gone\"}\n{\"command\": \"set_fri");
    ::close(fd);
  }
  std::this_thread::sleep_for(100ms);
  const json status = run.call("{\"command\": \"status\"}");
  EXPECT_TRUE(status.at("ok").get<bool>());
  EXPECT_EQ(status.at("counts").at("markers"), 20) << "each whole line applied, each half line dropped";
  const LiveResult& result = run.join();
  EXPECT_EQ(result.loop.reason, realtime::StopReason::tick_limit_reached);
  EXPECT_EQ(log.records.size(), 20U);
}

// 10 000 commands per second from one client for 1 s (20 000 in 2 s here): every one is answered, ok
// or busy; none is lost; the loop runs every tick.
TEST(ControlEndpoint, AFloodOfTenThousandCommandsPerSecondIsAnsweredAndTheLoopKeepsItsPeriod) {
  constexpr int commands = 20'000;
  realtime::TimingSummary idle;  // the same run without a client, for the figures printed
  {
    ControlledRun baseline("control-flood-baseline", 3000);
    idle = baseline.join().timing;
  }
  ControlledRun run("control-flood", 3000);
  std::this_thread::sleep_for(100ms);
  const int fd = connect_to(run.socket());
  ASSERT_GE(fd, 0);
  std::atomic<bool> done{false};
  std::size_t answered = 0, ok = 0, busy = 0;
  std::thread reader([&] {
    std::string buffer;
    char chunk[65536];
    timeval poll_interval{0, 50'000};
    ::setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &poll_interval, sizeof poll_interval);
    const auto deadline = std::chrono::steady_clock::now() + 10s;
    while (answered < static_cast<std::size_t>(commands) && std::chrono::steady_clock::now() < deadline) {
      const ssize_t got = ::recv(fd, chunk, sizeof chunk, 0);
      if (got <= 0) continue;
      buffer.append(chunk, static_cast<std::size_t>(got));
      for (std::size_t newline; (newline = buffer.find('\n')) != std::string::npos;) {
        const json answer = json::parse(buffer.substr(0, newline));
        buffer.erase(0, newline + 1);
        ++answered;
        if (answer.at("ok").get<bool>()) {
          ++ok;
        } else if (answer.at("error").get<std::string>().starts_with("busy")) {
          ++busy;
        }
      }
    }
    done = true;
  });
  const auto start = std::chrono::steady_clock::now();
  for (int index = 0; index < commands; ++index) {
    send_all(fd, fmt::format("{{\"id\": {}, \"command\": \"set_wind\", \"velocity_y\": {}}}\n", index, index % 10));
    // 10 per ms: 10 000 per second.
    if (index % 10 == 9) std::this_thread::sleep_until(start + std::chrono::milliseconds(index / 10 + 1));
  }
  reader.join();
  ::close(fd);
  const LiveResult& result = run.join();
  EXPECT_EQ(answered, static_cast<std::size_t>(commands)) << "every command gets an answer";
  EXPECT_EQ(ok + busy, answered);
  EXPECT_GT(ok, static_cast<std::size_t>(commands) / 2);
  EXPECT_EQ(result.loop.reason, realtime::StopReason::tick_limit_reached);
  std::printf(
      "flood: %zu answered, %zu applied, %zu busy; loop with the flood: overruns %llu, skipped %llu, wake latency "
      "p99 %.1f us, max %.1f us, compute p50 %.1f p90 %.1f p99 %.1f us; without a client: overruns %llu, skipped "
      "%llu, p99 %.1f us, max %.1f us, compute p50 %.1f p90 %.1f p99 %.1f us\n",
      answered, ok, busy, static_cast<unsigned long long>(result.timing.overruns),
      static_cast<unsigned long long>(result.timing.skipped_ticks),
      static_cast<double>(result.timing.wake_latency.p99) * 1e-3,
      static_cast<double>(result.timing.wake_latency.max) * 1e-3,
      static_cast<double>(result.timing.compute_time.p50) * 1e-3,
      static_cast<double>(result.timing.compute_time.p90) * 1e-3,
      static_cast<double>(result.timing.compute_time.p99) * 1e-3, static_cast<unsigned long long>(idle.overruns),
      static_cast<unsigned long long>(idle.skipped_ticks), static_cast<double>(idle.wake_latency.p99) * 1e-3,
      static_cast<double>(idle.wake_latency.max) * 1e-3, static_cast<double>(idle.compute_time.p50) * 1e-3,
      static_cast<double>(idle.compute_time.p90) * 1e-3, static_cast<double>(idle.compute_time.p99) * 1e-3);
  // The loop never waits for the endpoint: its own work per tick, 10 commands included, stays within
  // the 1 ms period. The compute time is wall time, so a tick preempted by the test's own sender,
  // reader and endpoint threads (four runnable threads on a 2-CPU machine) counts the wait: with three
  // busy processes beside it the p99 reached 2.5 ms, the p90 at most 114 us and the p50 9 us (the run
  // without a client: p90 12 us). A loop that waited for the endpoint would wait on most ticks, so
  // the p90 is the test; skipped ticks and wake-up latency, the machine's scheduling, are printed.
  EXPECT_LT(result.timing.compute_time.p90, 1'000'000U) << "ns: within the period";
}

TEST(ControlEndpoint, BeyondSixteenClientsAConnectionIsRefusedWithAReason) {
  ControlledRun run("control-clients", 5000);
  std::this_thread::sleep_for(50ms);
  std::vector<int> clients;
  for (int index = 0; index < 16; ++index) {
    clients.push_back(connect_to(run.socket()));
    ASSERT_GE(clients.back(), 0);
  }
  std::this_thread::sleep_for(100ms);
  const int extra = connect_to(run.socket());
  ASSERT_GE(extra, 0);
  const std::vector<std::string> refusal = read_lines(extra, 1);
  ASSERT_EQ(refusal.size(), 1U);
  EXPECT_NE(refusal[0].find("too many connections"), std::string::npos) << refusal[0];
  ::close(extra);
  // The python client says the endpoint's reason; it said "[Errno 32] Broken pipe" (its request
  // written to a connection the endpoint had closed after the refusal).
  write_file(run.socket().parent_path() / "refused.py", R"(
import sys
sys.path.insert(0, sys.argv[1] + "/tools")
from hilemu_ctl import Control, ControlError
try:
    Control(sys.argv[2]).status()
except ControlError as error:
    print(error)
)");
  const std::string command = "/usr/bin/python3 '" + (run.socket().parent_path() / "refused.py").string() + "' '" +
                              HILEMU_SOURCE_DIR + "' '" + run.socket().string() + "' 2>&1";
  std::string output;
  FILE* pipe = ::popen(command.c_str(), "r");
  ASSERT_NE(pipe, nullptr);
  char chunk[4096];
  for (std::size_t got; (got = std::fread(chunk, 1, sizeof chunk, pipe)) > 0;) output.append(chunk, got);
  ::pclose(pipe);
  EXPECT_NE(output.find("status: too many connections (16)"), std::string::npos) << output;
  ::close(clients.back());
  clients.pop_back();
  std::this_thread::sleep_for(100ms);
  EXPECT_TRUE(run.call("{\"command\": \"status\"}").at("ok").get<bool>()) << "a freed place is taken again";
  for (const int fd : clients) ::close(fd);
  EXPECT_EQ(run.join().loop.reason, realtime::StopReason::tick_limit_reached);
  EXPECT_EQ(run.endpoint().statistics().refused_connections, 2U);
}

TEST(ControlEndpoint, StopEndsTheRunAtItsTick) {
  ControlledRun run("control-stop", 100'000);
  std::this_thread::sleep_for(200ms);
  const json answer = run.call("{\"command\": \"stop\"}");
  ASSERT_TRUE(answer.at("ok").get<bool>());
  const LiveResult& result = run.join();
  EXPECT_TRUE(result.stopped_by_control);
  EXPECT_EQ(run.session().last_tick().value_or(0), answer.at("tick").get<std::uint64_t>());
}

// Record a run driven by commands (friction, wind, a scenario started and stopped, markers, stop),
// then `hilemu replay DIR --check`: zero differences, the markers in its summary; and a replay
// without control.log differs (the commands mattered).
// Scenario, friction, wind, live faults (seeded noise, seeded drops, a clear) and markers: the replay
// applies each at its tick and gives the same bytes.
TEST(ControlRecording, ARunWithCommandsReplaysToZeroDifferences) {
  ScratchDirectory directory("control-record");
  const auto recording = directory.path() / "run";
  {
    const hil::Setup setup = load_setup({});
    RecorderOptions record;
    record.directory = recording;
    record.step = std::chrono::milliseconds(1);
    Recorder recorder(record, make_recording_config(setup, {"vcan0"}));
    ControlledRun run("control-record-run", 100'000, &recorder);
    std::this_thread::sleep_for(100ms);
    for (const char* line :
         {"{\"command\": \"scenario.start\", \"name\": \"step_steer\", \"options\": {\"speed\": 60}}",
          "{\"command\": \"marker\", \"text\": \"steer\"}",
          "{\"command\": \"set_friction\", \"value\": 0.4, \"wheels\": [\"FL\", \"RL\"]}",
          "{\"command\": \"set_wind\", \"velocity_y\": 12}",
          "{\"command\": \"fault.inject\", \"fault\": {\"kind\": \"noise\", \"signal\": \"YAW_ACCEL.YawRate\", "
          "\"standard_deviation\": 2}}",
          "{\"command\": \"fault.inject\", \"fault\": {\"name\": \"drop\", \"kind\": \"drop\", \"message\": "
          "\"WHEEL_SPEEDS\", \"probability\": 0.3}}",
          "{\"command\": \"scenario.stop\"}", "{\"command\": \"fault.clear\", \"name\": \"drop\"}",
          "{\"command\": \"set_friction\", \"clear\": true}", "{\"command\": \"scenario.reset\"}",
          "{\"command\": \"marker\", \"text\": \"again\"}", "{\"command\": \"stop\"}"}) {
      std::this_thread::sleep_for(150ms);
      const json answer = run.call(line);
      ASSERT_TRUE(answer.at("ok").get<bool>()) << line << ": " << answer.dump();
    }
    EXPECT_TRUE(run.join().stopped_by_control);
    const RecorderStatistics recorded = recorder.stop("control");
    EXPECT_EQ(recorded.commands, 12U);
    EXPECT_EQ(recorded.dropped_commands, 0U);
  }
  const std::string control_log = read_file(recording / recording_control_file);
  EXPECT_NE(control_log.find(" {\"command\":\"marker\",\"text\":\"steer\"}\n"), std::string::npos) << control_log;

  ReplayRequest request;
  request.source = recording.string();
  request.check = true;
  request.quiet = true;
  const ReplayOutcome outcome = run_replay_request(request);
  EXPECT_EQ(outcome.exit_status, 0) << outcome.summary.render_text() << outcome.difference;
  const std::string summary = outcome.summary.render_text();
  EXPECT_NE(summary.find("identical to the recording"), std::string::npos) << summary;
  EXPECT_NE(summary.find(": steer"), std::string::npos) << summary;
  EXPECT_NE(summary.find(": again"), std::string::npos) << summary;

  // A command stamped after the recording's last tick was applied by no run: said, not passed over.
  write_file(recording / recording_control_file, control_log + "99999999 {\"command\":\"marker\",\"text\":\"late\"}\n");
  const ReplayOutcome late = run_replay_request(request);
  EXPECT_EQ(late.exit_status, 0);
  std::string warnings;
  for (const std::string& warning : late.warnings) warnings += warning + "\n";
  EXPECT_NE(warnings.find("control.log: 1 command after the recording's last tick (the last at tick 99999999) not "
                          "applied"),
            std::string::npos)
      << warnings;

  std::filesystem::remove(recording / recording_control_file);
  EXPECT_EQ(run_replay_request(request).exit_status, 1) << "without its commands the replay is another run";
}

// control.log is input of a replay someone may mail you: each bad line is refused with its file:line:column
// before any tick runs, and a line longer than any the recorder writes is refused at its line without
// being kept (before, a file without line ends was read as one line, its whole size in memory).
TEST(ControlRecording, AControlLogsBadLinesAreRefusedAtTheirLineAndColumn) {
  ScratchDirectory directory("control-log");
  const hil::Setup setup = load_setup({});
  const std::filesystem::path file = directory.path() / "control.log";
  const auto refusal = [&](const std::string& text) {
    write_file(file, text);
    try {
      ControlLog log(file, setup);
    } catch (const ReplayError& error) {
      return std::string(error.what());
    }
    return std::string("accepted");
  };
  write_file(file,
             "5 {\"command\":\"marker\",\"text\":\"a\"}\n\n5 {\"command\":\"set_wind\",\"velocity_y\":3}\r\n"
             "9 {\"command\":\"scenario.stop\"}");
  ControlLog commands(file, setup);
  ASSERT_EQ(commands.size(), 3U) << "a blank line is no command, CRLF and a last line without its end are read";
  EXPECT_EQ(commands.last_tick(), 9U);
  commands.take();
  ASSERT_NE(commands.peek(), nullptr);
  EXPECT_EQ(commands.peek()->tick, 5U);
  EXPECT_EQ(commands.take().line, 3U);
  EXPECT_EQ(commands.take().tick, 9U);
  EXPECT_EQ(commands.peek(), nullptr);
  EXPECT_EQ(refusal("5 {\"command\":\"status\"}\n"),
            file.string() + ":1:3: error: status is a read, which changes nothing and is never recorded");

  const std::string where = file.string() + ":";
  EXPECT_EQ(refusal("5 {\"command\":\"stop\"}\nfive {\"command\":\"stop\"}\n"),
            where + "2:1: error: a line is `<tick> <JSON command>`");
  EXPECT_EQ(refusal("7 {\"command\":\"stop\"}\n6 {\"command\":\"stop\"}\n"),
            where + "2:1: error: tick 6 is before the previous line's 7");
  const auto prefix = [](const std::string& text, const std::string& start) { return text.substr(0, start.size()); };
  const std::string bad_value = where + "1:4: error: ";
  EXPECT_EQ(prefix(refusal("12 {\"command\":\"set_friction\",\"value\":9}\n"), bad_value), bad_value);
  EXPECT_EQ(refusal("3 {\"command\":\"set_friction\",\"value\":1e400}\n"),
            where + "1:3: error: a number is beyond the range of a double (about 1.8e308)");
  const std::string long_marker =
      "3 {\"command\":\"marker\",\"text\":\"" + std::string(max_control_log_line_bytes, 'x') + "\"}";
  const std::string too_long = where + "2:1: error: the line is longer than 131072 bytes";
  EXPECT_EQ(prefix(refusal("1 {\"command\":\"stop\"}\n" + long_marker), too_long), too_long);
  // A marker with the most text the live endpoint takes is read back.
  const std::string longest =
      "{\"command\":\"marker\",\"text\":\"" + std::string(control::max_marker_bytes, 'y') + "\"}";
  write_file(file, "4 " + longest + "\n");
  EXPECT_EQ(ControlLog(file, setup).size(), 1U);
}

// control.log is read as the replay takes its commands, a block ahead, and none of it is held: a
// file changed between the first pass and the second is refused at the block, none of it applied.
TEST(ControlRecording, AControlLogIsReadAsItIsTakenAndAChangeBetweenThePassesIsRefused) {
  ScratchDirectory directory("control-log-stream");
  const hil::Setup setup = load_setup({});
  const std::filesystem::path file = directory.path() / "control.log";
  std::string text;
  const std::size_t count = 3 * control_log_block + 7;
  for (std::size_t index = 0; index < count; ++index) {
    text += std::to_string(index) + " {\"command\":\"marker\",\"text\":\"m" + std::to_string(index) + "\"}" +
            std::string(200, ' ') + "\n";  // 240 bytes a line
  }
  write_file(file, text);
  ControlLog whole(file, setup);
  ASSERT_EQ(whole.size(), count);
  for (std::size_t index = 0; index < count; ++index) {
    ASSERT_NE(whole.peek(), nullptr) << index;
    EXPECT_EQ(whole.take().command->text, "m" + std::to_string(index));
  }
  EXPECT_EQ(whole.peek(), nullptr);

  ControlLog changed(file, setup);
  for (std::size_t index = 0; index < 2 * control_log_block; ++index) {
    ASSERT_NE(changed.peek(), nullptr);
    changed.take();
  }
  // In the third block, 40 kB past what the second pass has read (a read buffers 8 kB ahead).
  const std::string edited = "\"m" + std::to_string(2 * control_log_block + 170) + "\"";
  write_file(file, text.replace(text.find(edited), edited.size(), "\"M" + edited.substr(2)));
  try {
    changed.peek();
    ADD_FAILURE() << "the changed block was handed out";
  } catch (const ReplayError& error) {
    EXPECT_EQ(std::string(error.what()), file.string() + ": error: the file changed while it was replayed: commands " +
                                             std::to_string(2 * control_log_block + 1) + " to " +
                                             std::to_string(3 * control_log_block) + " are not those read first");
  }
}

TEST(ControlClient, KeyValueArgumentsBecomeTheRequest) {
  EXPECT_EQ(json::parse(control::request_line("set_friction", {"value=0.3", "wheels=[\"FL\",\"RL\"]"})),
            json({{"id", 1}, {"command", "set_friction"}, {"value", 0.3}, {"wheels", {"FL", "RL"}}}));
  EXPECT_EQ(json::parse(control::request_line("scenario.start", {"name=step_steer", "options.speed=80"})),
            json({{"id", 1}, {"command", "scenario.start"}, {"name", "step_steer"}, {"options", {{"speed", 80}}}}));
  EXPECT_EQ(json::parse(control::request_line("{\"command\":\"status\"}", {})), json({{"command", "status"}}));
  EXPECT_THROW(control::request_line("marker", {"lap 2"}), UsageError);
}

// The shell and Python clients as a user runs them, against a live endpoint: `hilemu ctl` and
// tools/hilemu_ctl.py (imported as a module), each answer checked.
TEST(ControlClient, HilemuCtlAndThePythonClientDriveARun) {
  ControlledRun run("control-clients-cli", 100'000);
  std::this_thread::sleep_for(100ms);
  const std::string socket = run.socket().string();
  const CommandResult status = run_hilemu("ctl --socket '" + socket + "' status");
  EXPECT_EQ(status.status, 0) << status.output;
  EXPECT_NE(status.output.find("\"emulator_state\""), std::string::npos) << status.output;
  const CommandResult bad = run_hilemu("ctl --socket '" + socket + "' set_friction value=9");
  EXPECT_EQ(bad.status, 2) << bad.output;
  EXPECT_NE(bad.output.find("outside (0, 2]"), std::string::npos) << bad.output;
  const CommandResult nobody = run_hilemu("ctl --socket '" + socket + ".absent' status");
  EXPECT_EQ(nobody.status, 2) << nobody.output;
  EXPECT_NE(nobody.output.find("cannot connect"), std::string::npos) << nobody.output;

  const std::string script = R"(
import sys
sys.path.insert(0, sys.argv[1] + "/tools")
from hilemu_ctl import Control, ControlError
with Control(sys.argv[2]) as control:
    assert control.status()["ok"]
    answer = control.set_friction(0.5, wheels=["FL", "RR"])
    assert answer["tick"] > 0, answer
    assert control.status()["friction_override"] == [0.5, None, None, 0.5]
    control.marker("from python")
    answer = control.inject_fault({"name": "yaw", "kind": "stuck", "signal": "YAW_ACCEL.YawRate", "value": 0})
    assert answer["name"] == "yaw", answer
    assert [fault["name"] for fault in control.status()["faults"]] == ["yaw"]
    try:
        control.inject_fault({"kind": "stuck", "signal": "YAW_ACCEL.YawRat", "value": 0})
        raise SystemExit("no error")
    except ControlError as error:
        assert "YawRate" in str(error), error
    control.stop()
print("python client ok")
)";
  write_file(run.socket().parent_path() / "client.py", script);
  const std::string command = "/usr/bin/python3 '" + (run.socket().parent_path() / "client.py").string() + "' '" +
                              HILEMU_SOURCE_DIR + "' '" + socket + "' 2>&1";
  std::string output;
  FILE* pipe = ::popen(command.c_str(), "r");
  ASSERT_NE(pipe, nullptr);
  char chunk[4096];
  for (std::size_t got; (got = std::fread(chunk, 1, sizeof chunk, pipe)) > 0;) output.append(chunk, got);
  EXPECT_EQ(::pclose(pipe), 0) << output;
  EXPECT_NE(output.find("python client ok"), std::string::npos) << output;
  EXPECT_TRUE(run.join().stopped_by_control);
}

}  // namespace
}  // namespace hilemu::hil
