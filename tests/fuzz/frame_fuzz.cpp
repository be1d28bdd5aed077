// libFuzzer target for the link's decoder: any byte stream, as a corrupted or hostile line would
// deliver it. Promises checked: no crash, no read or write out of bounds (ASan), no undefined
// behaviour (UBSan); every frame delivered decodes as its type or is refused; a delivered frame
// re-encodes to bytes that decode to the same frame.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <span>

#include "device/codec/cobs.hpp"
#include "device/codec/frame_codec.hpp"
#include "device/codec/messages.hpp"

namespace {

using namespace dorsa::device;

void decode_as_its_type(const Frame& f) {
  switch (f.type) {
    case MessageType::hello:
      (void)decode_hello(f);
      break;
    case MessageType::hello_reply:
      (void)decode_hello_reply(f);
      break;
    case MessageType::configure:
      if (const auto c = decode_configure(f)) (void)c->controller_name();
      break;
    case MessageType::configure_joint:
      (void)decode_configure_joint(f);
      break;
    case MessageType::attach_report:
      (void)decode_attach_report(f);
      break;
    case MessageType::reference:
      (void)decode_reference(f);
      break;
    case MessageType::telemetry:
      (void)decode_telemetry(f);
      break;
    case MessageType::stop:
      (void)decode_stop(f);
      break;
    case MessageType::heartbeat:
      (void)decode_heartbeat(f);
      break;
    case MessageType::ack:
      (void)decode_ack(f);
      break;
    case MessageType::error:
      (void)decode_error(f);
      break;
    default:
      break;
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  FrameDecoder decoder;
  std::uint64_t delivered = 0;
  for (std::size_t i = 0; i < size; ++i) {
    if (!decoder.push(data[i])) continue;
    ++delivered;
    const Frame frame = decoder.frame();
    decode_as_its_type(frame);
    WireFrame wire{};
    const std::size_t n = encode_frame(frame, wire);
    if (n == 0 || n > wire.size()) std::abort();  // a delivered frame must be encodable
    FrameDecoder again;
    bool back = false;
    for (std::size_t k = 0; k < n; ++k)
      back = again.push(wire[k]);
    if (!back || again.frame().type != frame.type || again.frame().sequence != frame.sequence ||
        again.frame().length != frame.length)
      std::abort();
    for (std::size_t k = 0; k < frame.length; ++k)
      if (again.frame().payload[k] != frame.payload[k]) std::abort();
  }
  if (decoder.statistics().frames != delivered || decoder.statistics().bytes != size) std::abort();
  // COBS alone, into a buffer that is often too small.
  std::uint8_t out[32];
  (void)cobs_decode({data, size}, std::span<std::uint8_t>(out, sizeof out));
  return 0;
}
