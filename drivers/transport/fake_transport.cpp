#include "drivers/transport/fake_transport.hpp"

#include "core/common/error.hpp"

namespace omni::drivers {

void FakeTransport::require_connected() const {
  if (!connected_) throw DeviceError("fake: link lost");
}

void FakeTransport::write(std::string_view bytes, Deadline) {
  require_connected();
  tx_.append(bytes);
  if (responder_) rx_.append(responder_(bytes));
}

std::string FakeTransport::read_until(char delimiter, Deadline) {
  require_connected();
  const auto pos = rx_.find(delimiter);
  if (pos == std::string::npos) throw TimeoutError("fake: no complete reply");
  std::string out = rx_.substr(0, pos + 1);
  rx_.erase(0, pos + 1);
  return out;
}

std::string FakeTransport::read_exact(std::size_t n, Deadline) {
  require_connected();
  if (rx_.size() < n) throw TimeoutError("fake: not enough bytes");
  std::string out = rx_.substr(0, n);
  rx_.erase(0, n);
  return out;
}

std::string FakeTransport::read_available() {
  require_connected();
  std::string out;
  out.swap(rx_);
  return out;
}

void FakeTransport::reconnect(Deadline) {
  connected_ = true;
  rx_.clear();
  ++reconnects_;
}

}  // namespace omni::drivers
