#include "usvs/IgtlConnection.h"

#include <netinet/in.h>
#include <netinet/tcp.h>
#include <sys/socket.h>

#include <algorithm>
#include <chrono>
#include <cstring>
#include <stdexcept>
#include <thread>
#include <vector>

#include <igtlClientSocket.h>
#include <igtlImageMessage.h>
#include <igtlMessageHeader.h>
#include <igtlServerSocket.h>
#include <igtlStatusMessage.h>
#include <igtlStringMessage.h>
#include <igtlTimeStamp.h>
#include <igtlTransformMessage.h>
#include <igtl_header.h>
#include <Eigen/LU>

#include "usvs/Pose.h"

namespace usvs {

namespace {

/** The file descriptor of an igtl::Socket, which OpenIGTLink 1.11 keeps protected. */
struct SocketDescriptor : igtl::Socket {
  static int of(igtl::Socket& s) { return s.*(&SocketDescriptor::m_SocketDescriptor); }
};

}  // namespace

class IgtlConnection::Socket {
 public:
  /** Sends without delay (TCP_NODELAY): a frame's answer is two small messages (TRANSFORM,
   *  STRING), and Nagle's algorithm would hold the second until the peer acknowledged the
   *  first, which its delayed acknowledgement puts off by up to tens of milliseconds. */
  explicit Socket(igtl::Socket::Pointer s) : socket(std::move(s)) {
    const int on = 1;
    setsockopt(SocketDescriptor::of(*socket), IPPROTO_TCP, TCP_NODELAY, &on, sizeof on);
  }
  igtl::Socket::Pointer socket;
};

class IgtlServer::Listener {
 public:
  igtl::ServerSocket::Pointer socket = igtl::ServerSocket::New();
};

namespace {

constexpr double kMm = 1e-3;

/** Big-endian unsigned integer of \p n bytes at \p p. */
std::uint64_t bigEndian(const unsigned char* p, int n) {
  std::uint64_t v = 0;
  for (int i = 0; i < n; ++i) v = (v << 8) | p[i];
  return v;
}

/** Reads exactly \p n bytes: timeout only when nothing came at all. */
IgtlReceive readExactly(igtl::Socket& s, void* buffer, std::int64_t n) {
  auto* p = static_cast<char*>(buffer);
  std::int64_t got = 0;
  while (got < n) {
    const int r = s.Receive(p + got, int(std::min<std::int64_t>(n - got, 1 << 30)), 1);
    if (r == 0) return IgtlReceive::closed;
    if (r < 0) {
      if (got == 0) return IgtlReceive::timeout;
      return IgtlReceive::bad_message;  // a message cut off mid-way
    }
    got += r;
  }
  return IgtlReceive::ok;
}

/** The matrix as OpenIGTLink holds it (translation in mm) from \p M (translation in m). */
void toIgtl(const vpHomogeneousMatrix& M, igtl::Matrix4x4& m) {
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) m[r][c] = float(M[r][c] * (c == 3 && r < 3 ? 1 / kMm : 1.0));
}

vpHomogeneousMatrix fromIgtl(const igtl::Matrix4x4& m) {
  vpHomogeneousMatrix M;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c) M[r][c] = double(m[r][c]) * (c == 3 ? kMm : 1.0);
  return M;
}

bool send(igtl::Socket& s, igtl::MessageBase& message) {
  message.Pack();
  return s.Send(message.GetPackPointer(), message.GetPackSize()) != 0;
}

void stamp(igtl::MessageBase& message, double timestamp_s) {
  igtl::TimeStamp::Pointer ts = igtl::TimeStamp::New();
  ts->SetTime(timestamp_s);
  message.SetTimeStamp(ts);
}

/** Whether \p M's 3×3 block is a rotation (unit orthogonal axes, right-handed) to float precision. */
bool isRotation(const vpHomogeneousMatrix& M) {
  const Eigen::Matrix3d R = toEigen(M.getRotationMatrix());  // the block as it is, checked or not
  return (R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() < 1e-4 && R.determinant() > 0;
}

/** The IMAGE body of \p image into \p out; false with \p why for what usvs does not take. */
bool readImage(igtl::ImageMessage& image, IgtlMessage& out, std::string* why) {
  int size[3], sub[3], offset[3];
  image.GetDimensions(size);
  image.GetSubVolume(sub, offset);
  if (image.GetScalarType() != igtl::ImageMessage::TYPE_UINT8 || image.GetNumComponents() != 1) {
    *why = "an IMAGE of 8-bit grey pixels (scalar type uint8, one component) expected";
    return false;
  }
  if (size[2] != 1 || size[0] < 2 || size[1] < 2 || sub[0] != size[0] || sub[1] != size[1] || sub[2] != 1) {
    *why = "an IMAGE of one whole 2D slice expected (size " + std::to_string(size[0]) + "×" + std::to_string(size[1]) +
           "×" + std::to_string(size[2]) + ")";
    return false;
  }
  float spacing[3];
  image.GetSpacing(spacing);
  if (!(spacing[0] > 0) || std::abs(spacing[0] - spacing[1]) > 1e-6f * spacing[0]) {
    *why = "an IMAGE with square pixels expected (spacing " + std::to_string(spacing[0]) + " × " +
           std::to_string(spacing[1]) + " mm)";
    return false;
  }
  igtl::Matrix4x4 m;
  image.GetMatrix(m);
  out.matrix = fromIgtl(m);
  if (image.GetCoordinateSystem() == igtl::ImageMessage::COORDINATE_RAS) {  // RAS → LPS: x and y flip
    for (int c = 0; c < 4; ++c) {
      out.matrix[0][c] = -out.matrix[0][c];
      out.matrix[1][c] = -out.matrix[1][c];
    }
  }
  if (!isRotation(out.matrix)) {
    *why = "an IMAGE matrix with orthonormal right-handed axes expected";
    return false;
  }
  ImageGeometry g;
  g.width = size[0];
  g.height = size[1];
  g.pixel_m = double(spacing[0]) * kMm;
  out.image.geometry = g;
  out.image.pixels.create(g.height, g.width);
  std::memcpy(out.image.pixels.data, image.GetScalarPointer(), std::size_t(g.width) * std::size_t(g.height));
  return true;
}

}  // namespace

bool sameDevice(const std::string& received, const std::string& name) {
  return received == name.substr(0, kIgtlDeviceNameSize);
}

IgtlConnection::IgtlConnection(std::unique_ptr<Socket> socket) : socket_(std::move(socket)) {}
IgtlConnection::~IgtlConnection() {
  if (socket_ && socket_->socket) socket_->socket->CloseSocket();
}

std::unique_ptr<IgtlConnection> IgtlConnection::connect(const std::string& host, int port, double timeout_s,
                                                        std::string* why) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  for (;;) {
    igtl::ClientSocket::Pointer client = igtl::ClientSocket::New();
    if (client->ConnectToServer(host.c_str(), port) == 0)
      return std::make_unique<IgtlConnection>(std::make_unique<Socket>(igtl::Socket::Pointer(client)));
    if (std::chrono::steady_clock::now() > deadline) {
      if (why) *why = "no OpenIGTLink server at " + host + ":" + std::to_string(port);
      return nullptr;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
}

IgtlReceive IgtlConnection::receive(IgtlMessage& out, double timeout_s, std::string* why) {
  igtl::Socket& s = *socket_->socket;
  std::string dummy;
  if (!why) why = &dummy;
  s.SetReceiveTimeout(timeout_s > 0 ? std::max(1, int(timeout_s * 1e3)) : 0);
  igtl::MessageHeader::Pointer header = igtl::MessageHeader::New();
  header->InitPack();
  IgtlReceive r = readExactly(s, header->GetPackPointer(), header->GetPackSize());
  if (r != IgtlReceive::ok) {
    if (r == IgtlReceive::bad_message) *why = "a message header cut off";
    return r;
  }
  const auto* raw = static_cast<const unsigned char*>(header->GetPackPointer());
  const std::uint64_t version = bigEndian(raw, 2);
  if (version != IGTL_HEADER_VERSION) {
    *why = "header version " + std::to_string(version) + " (usvs reads version-1 headers, OpenIGTLink protocol 2)";
    return IgtlReceive::bad_message;
  }
  const std::uint64_t body_size = bigEndian(raw + 42, 8);
  if (body_size > std::uint64_t(kMaxBodyBytes)) {
    *why = "a body of " + std::to_string(body_size) + " bytes (at most " + std::to_string(kMaxBodyBytes) + ")";
    return IgtlReceive::bad_message;
  }
  header->Unpack();
  out = IgtlMessage();
  out.type = header->GetDeviceType();
  out.device = header->GetDeviceName();
  igtl::TimeStamp::Pointer ts = igtl::TimeStamp::New();
  header->GetTimeStamp(ts);
  out.timestamp_s = ts->GetTimeStamp();

  auto readBody = [&](igtl::MessageBase& message) {
    message.SetMessageHeader(header);
    message.AllocatePack();
    const IgtlReceive body = readExactly(s, message.GetPackBodyPointer(), message.GetPackBodySize());
    if (body != IgtlReceive::ok) {
      *why = "a " + out.type + " body cut off";
      return IgtlReceive::bad_message;  // a timeout or a close mid-message: the message is broken
    }
    if (!(message.Unpack(1) & igtl::MessageHeader::UNPACK_BODY)) {
      *why = "a " + out.type + " body that fails its CRC or does not parse";
      return IgtlReceive::bad_message;
    }
    return IgtlReceive::ok;
  };
  if (out.type == "IMAGE") {
    igtl::ImageMessage::Pointer image = igtl::ImageMessage::New();
    if ((r = readBody(*image)) != IgtlReceive::ok) return r;
    if (!readImage(*image, out, why)) return IgtlReceive::bad_message;
    out.kind = IgtlMessage::Kind::image;
  } else if (out.type == "TRANSFORM") {
    igtl::TransformMessage::Pointer transform = igtl::TransformMessage::New();
    if ((r = readBody(*transform)) != IgtlReceive::ok) return r;
    igtl::Matrix4x4 m;
    transform->GetMatrix(m);
    out.matrix = fromIgtl(m);
    out.kind = IgtlMessage::Kind::transform;
  } else if (out.type == "STRING") {
    igtl::StringMessage::Pointer text = igtl::StringMessage::New();
    if ((r = readBody(*text)) != IgtlReceive::ok) return r;
    out.text = text->GetString();
    out.kind = IgtlMessage::Kind::string;
  } else {
    std::vector<char> skipped(body_size);
    if (readExactly(s, skipped.data(), std::int64_t(body_size)) != IgtlReceive::ok) {
      *why = "a " + out.type + " body cut off";
      return IgtlReceive::bad_message;
    }
  }
  return IgtlReceive::ok;
}

bool IgtlConnection::sendImage(const std::string& device, const BScan& image, const vpHomogeneousMatrix& wMc,
                               double timestamp_s) {
  igtl::ImageMessage::Pointer m = igtl::ImageMessage::New();
  const ImageGeometry& g = image.geometry;
  m->SetDimensions(g.width, g.height, 1);
  const float s = float(g.pixel_m / kMm);
  m->SetSpacing(s, s, s);
  m->SetScalarTypeToUint8();
  m->SetCoordinateSystem(igtl::ImageMessage::COORDINATE_LPS);
  m->SetDeviceName(device.c_str());
  igtl::Matrix4x4 matrix;
  toIgtl(wMc, matrix);
  m->SetMatrix(matrix);
  stamp(*m, timestamp_s);
  m->AllocateScalars();
  auto* out = static_cast<unsigned char*>(m->GetScalarPointer());
  for (int v = 0; v < g.height; ++v) std::memcpy(out + std::size_t(v) * g.width, image.pixels.ptr(v), g.width);
  return send(*socket_->socket, *m);
}

bool IgtlConnection::sendTransform(const std::string& device, const vpHomogeneousMatrix& M, double timestamp_s) {
  igtl::TransformMessage::Pointer m = igtl::TransformMessage::New();
  m->SetDeviceName(device.c_str());
  igtl::Matrix4x4 matrix;
  toIgtl(M, matrix);
  m->SetMatrix(matrix);
  stamp(*m, timestamp_s);
  return send(*socket_->socket, *m);
}

bool IgtlConnection::sendString(const std::string& device, const std::string& text) {
  igtl::StringMessage::Pointer m = igtl::StringMessage::New();
  m->SetDeviceName(device.c_str());
  m->SetString(text.c_str());
  return send(*socket_->socket, *m);
}

bool IgtlConnection::sendStatus(const std::string& device, int code, const std::string& name, const std::string& text) {
  igtl::StatusMessage::Pointer m = igtl::StatusMessage::New();
  m->SetDeviceName(device.c_str());
  m->SetCode(code);
  m->SetSubCode(0);
  m->SetErrorName(name.substr(0, 19).c_str());
  m->SetStatusString(text.c_str());
  return send(*socket_->socket, *m);
}

IgtlServer::IgtlServer(int port) : listener_(std::make_unique<Listener>()) {
  if (listener_->socket->CreateServer(port) < 0)
    throw std::runtime_error("cannot listen on port " + std::to_string(port));
  port_ = listener_->socket->GetServerPort();
}

IgtlServer::~IgtlServer() { listener_->socket->CloseSocket(); }

std::unique_ptr<IgtlConnection> IgtlServer::accept(double timeout_s) {
  igtl::ClientSocket::Pointer client =
      listener_->socket->WaitForConnection(static_cast<unsigned long>(std::max(1.0, timeout_s * 1e3)));
  if (!client) return nullptr;
  return std::make_unique<IgtlConnection>(
      std::make_unique<IgtlConnection::Socket>(igtl::Socket::Pointer(client.GetPointer())));
}

}  // namespace usvs
