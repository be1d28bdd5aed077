// Writes the frame fuzzer's seed corpus: one file of valid frames per message type, and one of a
// stream of them with garbage between. Run by ctest (a fixture) and by scripts/fuzz.sh.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "device/codec/frame_codec.hpp"
#include "device/codec/messages.hpp"

using namespace dorsa::device;

namespace {

void append(std::vector<std::uint8_t>& out, Frame f, std::uint8_t seq) {
  f.sequence = seq;
  WireFrame w{};
  const std::size_t n = encode_frame(f, w);
  out.insert(out.end(), w.begin(), w.begin() + static_cast<std::ptrdiff_t>(n));
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: frame_corpus DIR\n");
    return 2;
  }
  const std::filesystem::path dir = argv[1];
  std::filesystem::create_directories(dir);
  std::vector<std::pair<std::string, Frame>> frames;
  Frame f;
  encode(Hello{}, f);
  frames.emplace_back("hello", f);
  encode(HelloReply{kProtocolVersion, 1, 15, 23, 6, 10000}, f);
  frames.emplace_back("hello_reply", f);
  Configure c;
  c.set_controller("twisting");
  c.settings_hash = settings_hash("x");
  encode(c, f);
  frames.emplace_back("configure", f);
  ConfigureJoint j;
  j.joint = 5;
  j.min_deg = -45;
  j.max_deg = 85;
  j.gains = {0.006, 0.003, 20, 0, 150, 0.5, 0.003, 10};
  encode(j, f);
  frames.emplace_back("configure_joint", f);
  AttachReport a;
  a.pad_force_N = {1, 2, 3, 4, 5, 6};
  a.attached = 0x3F;
  encode(a, f);
  frames.emplace_back("attach_report", f);
  Reference r;
  for (Eigen::Index k = 0; k < r.position_deg.size(); ++k) {
    r.position_deg[k] = 0.7 * static_cast<double>(k) - 5;
    r.velocity_deg_s[k] = 0.1 * static_cast<double>(k);
  }
  encode(r, f);
  frames.emplace_back("reference", f);
  Telemetry t;
  t.tick = 1234;
  t.state = MasterState::running;
  t.angle_deg = r.position_deg;
  encode(t, f);
  frames.emplace_back("telemetry", f);
  encode(Stop{StopCategory::cut, 1}, f);
  frames.emplace_back("stop", f);
  encode(Heartbeat{1}, f);
  frames.emplace_back("heartbeat", f);
  encode(Ack{MessageType::start, 9, ErrorCode::none}, f);
  frames.emplace_back("ack", f);
  encode(Error{ErrorCode::bad_state, 0}, f);
  frames.emplace_back("error", f);
  for (const MessageType empty :
       {MessageType::attach_check, MessageType::start, MessageType::pause, MessageType::resume}) {
    encode_empty(empty, f);
    frames.emplace_back(std::string(message_name(empty)), f);
  }
  std::vector<std::uint8_t> stream{0x13, 0x37, 0x00};
  std::uint8_t seq = 0;
  for (const auto& [name, frame] : frames) {
    std::vector<std::uint8_t> one;
    append(one, frame, seq);
    std::ofstream(dir / ("frame-" + name), std::ios::binary)
        .write(reinterpret_cast<const char*>(one.data()), static_cast<std::streamsize>(one.size()));
    append(stream, frame, seq++);
    stream.push_back(0xA5);  // garbage between frames
  }
  std::ofstream(dir / "stream", std::ios::binary)
      .write(reinterpret_cast<const char*>(stream.data()),
             static_cast<std::streamsize>(stream.size()));
  return 0;
}
