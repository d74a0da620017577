// type="serial": the UART to the flight controller, through LibSerial.
#include <fcntl.h>
#include <sys/stat.h>
#include <termios.h>
#include <unistd.h>

#include <libserial/SerialPort.h>
#include <cerrno>
#include <exception>

#include "vtolpilot/hal/serial_backends.hpp"

namespace vtol {

namespace {

LibSerial::BaudRate to_libserial_baud(int baud) {
  switch (baud) {
    case 9600:
      return LibSerial::BaudRate::BAUD_9600;
    case 19200:
      return LibSerial::BaudRate::BAUD_19200;
    case 38400:
      return LibSerial::BaudRate::BAUD_38400;
    case 57600:
      return LibSerial::BaudRate::BAUD_57600;
    case 115200:
      return LibSerial::BaudRate::BAUD_115200;
    case 230400:
      return LibSerial::BaudRate::BAUD_230400;
    case 460800:
      return LibSerial::BaudRate::BAUD_460800;
    case 921600:
      return LibSerial::BaudRate::BAUD_921600;
    default:
      return LibSerial::BaudRate::BAUD_INVALID;
  }
}

}  // namespace

LibSerialLink::LibSerialLink(const SerialOptions& options)
    : SerialLink("serial:" + options.device, serial_health_options(options)), options_(options) {}

LibSerialLink::~LibSerialLink() {
  reader_.reset();  // before the fd it reads is closed
  if (port_) {
    try {
      if (port_->IsOpen()) port_->Close();
    } catch (const std::exception&) {  // nothing useful to do while tearing down
    }
  }
}

Status LibSerialLink::do_open() {
  const std::string& device = options_.device;
  const LibSerial::BaudRate baud = to_libserial_baud(options_.baud);
  if (baud == LibSerial::BaudRate::BAUD_INVALID) {
    return make_error(
        ErrorCode::kInvalidArgument,
        "serial " + device + ": baud " + std::to_string(options_.baud) + " is not a standard rate");
  }
  struct stat st {};
  if (::stat(device.c_str(), &st) != 0) {
    const int err = errno;
    return make_error(err == ENOENT ? ErrorCode::kNotFound : ErrorCode::kIo,
                      "serial " + device + ": " + serial_io::errno_text(err));
  }
  // LibSerial half-opens a non-terminal and then throws from its noexcept destructor, so make
  // sure it is a terminal first (this also gives a precise errno for permissions).
  const int probe = ::open(device.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (probe < 0) {
    return make_error(ErrorCode::kIo, "serial " + device + ": " + serial_io::errno_text(errno));
  }
  const bool is_tty = ::isatty(probe) == 1;
  const int tty_err = errno;
  ::close(probe);
  if (!is_tty) {
    return make_error(ErrorCode::kInvalidArgument, "serial " + device + ": not a terminal (" +
                                                       serial_io::errno_text(tty_err) + ")");
  }
  auto port = std::make_unique<LibSerial::SerialPort>();
  try {
    errno = 0;
    port->Open(device);
    port->SetBaudRate(baud);
    port->SetCharacterSize(LibSerial::CharacterSize::CHAR_SIZE_8);
    port->SetParity(LibSerial::Parity::PARITY_NONE);
    port->SetStopBits(LibSerial::StopBits::STOP_BITS_1);
    port->SetFlowControl(LibSerial::FlowControl::FLOW_CONTROL_NONE);
  } catch (const std::exception& e) {
    const int err = errno;
    try {
      if (port->IsOpen()) port->Close();
    } catch (const std::exception&) {
      port.release();  // leak it rather than let its destructor throw (terminate)
    }
    return make_error(ErrorCode::kIo,
                      "serial " + device + ": cannot open: " + e.what() +
                          (err != 0 ? " (" + serial_io::errno_text(err) + ")" : ""));
  }
  // LibSerial's settings are raw already; pin what the link relies on so that another LibSerial
  // version cannot change it silently: raw bytes (no echo, CR/LF mapping or XON/XOFF), bytes
  // with framing errors and breaks dropped, reads that return at once, a non-blocking fd.
  const int fd = port->GetFileDescriptor();
  termios tio{};
  if (::tcgetattr(fd, &tio) != 0) {
    return make_error(ErrorCode::kIo,
                      "serial " + device + ": tcgetattr: " + serial_io::errno_text(errno));
  }
  const speed_t speed = static_cast<speed_t>(baud);
  ::cfmakeraw(&tio);
  tio.c_iflag |= IGNBRK | IGNPAR;
  tio.c_cflag |= CLOCAL | CREAD;
  tio.c_cflag &= ~static_cast<tcflag_t>(CSTOPB | CRTSCTS);
  tio.c_cc[VMIN] = 0;
  tio.c_cc[VTIME] = 0;
  ::cfsetispeed(&tio, speed);
  ::cfsetospeed(&tio, speed);
  if (::tcsetattr(fd, TCSANOW, &tio) != 0) {
    return make_error(ErrorCode::kIo,
                      "serial " + device + ": tcsetattr: " + serial_io::errno_text(errno));
  }
  const int flags = ::fcntl(fd, F_GETFL);
  if (flags < 0 || ::fcntl(fd, F_SETFL, flags | O_NONBLOCK) != 0) {
    return make_error(ErrorCode::kIo,
                      "serial " + device + ": fcntl: " + serial_io::errno_text(errno));
  }
  port_ = std::move(port);
  reader_ = std::make_unique<serial_io::StampedReader>(fd, name());
  // Without the thread the link still works, stamped at each read.
  if (!reader_->start()) reader_.reset();
  return ok_status();
}

Expected<std::size_t> LibSerialLink::read(TimeUs now_us, std::vector<std::uint8_t>& out) {
  return read_joined(now_us, out);
}

Expected<std::size_t> LibSerialLink::read_timed(TimeUs now_us, std::vector<TimedBytes>& out) {
  if (!port_) {
    Error error = make_error(ErrorCode::kIo, name() + ": not open");
    mutable_health().on_failure(now_us, error);
    return error;
  }
  if (reader_) {
    return reported(now_us, reader_->take(now_us, out));
  }
  try {
    const int available = port_->GetNumberOfBytesAvailable();
    if (available <= 0) return std::size_t{0};
    LibSerial::DataBuffer buffer;
    // The bytes are already in the driver: reading exactly that many cannot block.
    port_->Read(buffer, static_cast<std::size_t>(available), 0);
    if (buffer.empty()) return std::size_t{0};
    out.push_back(TimedBytes{now_us, std::vector<std::uint8_t>(buffer.begin(), buffer.end())});
    mutable_health().on_success(now_us);
    return buffer.size();
  } catch (const std::exception& e) {
    Error error = make_error(ErrorCode::kIo, name() + ": read failed: " + e.what());
    mutable_health().on_failure(now_us, error);
    return error;
  }
}

Status LibSerialLink::write(TimeUs now_us, const std::uint8_t* data, std::size_t size) {
  if (!port_) {
    Error error = make_error(ErrorCode::kIo, name() + ": not open");
    mutable_health().on_failure(now_us, error);
    return error;
  }
  Status status = serial_io::write_all(port_->GetFileDescriptor(), data, size, 100, name());
  if (!status) mutable_health().on_failure(now_us, status.error());
  return status;
}

}  // namespace vtol
