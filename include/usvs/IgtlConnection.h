#pragma once
/** \file IgtlConnection.h
 *  One OpenIGTLink TCP connection (libOpenIGTLink 1.11: protocol version 2 messages with
 *  version-1 headers), the messages usvs sends and receives, in usvs's units: IMAGE (8-bit grey,
 *  one slice), TRANSFORM, STRING, STATUS. Matrices are in metres here, in mm on the wire.
 *  A header of another version than 1, a body that fails its CRC or does not parse, an IMAGE
 *  that is not one 8-bit grey slice with square pixels, or a body over kMaxBodyBytes is
 *  refused as a bad message. */
#include <cstdint>
#include <memory>
#include <string>

#include <visp3/core/vpHomogeneousMatrix.h>

#include "usvs/BScan.h"

namespace usvs {

/** Device names are at most 20 bytes in a version-1 header: a longer name travels cut to its first
 *  20 characters (the contract's ProbeToReferenceTarget as ProbeToReferenceTarg). */
constexpr std::size_t kIgtlDeviceNameSize = 20;

/** Whether the received device name \p received is \p name as it travels (cut to 20 bytes). */
bool sameDevice(const std::string& received, const std::string& name);

/** One received message. */
struct IgtlMessage {
  enum class Kind { image, transform, string, other };
  Kind kind = Kind::other;
  std::string type;            ///< the OpenIGTLink type name (IMAGE, TRANSFORM, ...)
  std::string device;          ///< its device name
  double timestamp_s = 0;      ///< its time stamp [s]
  BScan image;                 ///< image: the pixels, geometry from its size and spacing
  vpHomogeneousMatrix matrix;  ///< image: wMc (IgtlImage.h), transform: the matrix; translations in m
  std::string text;            ///< string
};

/** The outcome of a receive. */
enum class IgtlReceive { ok, timeout, closed, bad_message };

/** A connected OpenIGTLink socket. */
class IgtlConnection {
 public:
  /** Bodies larger than this are refused unread (a 4096² 8-bit image is 16 MiB). */
  static constexpr std::int64_t kMaxBodyBytes = 64ll << 20;

  /** Connects to \p host : \p port, trying again for up to \p timeout_s [s] (a server still
   *  starting); null with the reason in \p why when it cannot. */
  static std::unique_ptr<IgtlConnection> connect(const std::string& host, int port, double timeout_s, std::string* why);
  ~IgtlConnection();
  IgtlConnection(const IgtlConnection&) = delete;
  IgtlConnection& operator=(const IgtlConnection&) = delete;

  /** Waits up to \p timeout_s [s] for the next message (≤ 0: for ever); \p why says what was
   *  wrong with a bad one. */
  IgtlReceive receive(IgtlMessage& message, double timeout_s, std::string* why);
  /** \returns false when the connection is lost */
  bool sendImage(const std::string& device, const BScan& image, const vpHomogeneousMatrix& wMc, double timestamp_s);
  bool sendTransform(const std::string& device, const vpHomogeneousMatrix& M, double timestamp_s);
  bool sendString(const std::string& device, const std::string& text);
  /** A STATUS message: OpenIGTLink \p code (1 OK, 2 unknown error, 7 time out, ...), \p name
   *  (≤ 20 characters) and \p text. */
  bool sendStatus(const std::string& device, int code, const std::string& name, const std::string& text);

  class Socket;  ///< the libOpenIGTLink socket, private to the library
  explicit IgtlConnection(std::unique_ptr<Socket> socket);

 private:
  std::unique_ptr<Socket> socket_;
};

/** A listening OpenIGTLink server socket. */
class IgtlServer {
 public:
  /** Listens on \p port (0: any free port, port() says which).
   *  \throws std::runtime_error when the port cannot be bound */
  explicit IgtlServer(int port);
  ~IgtlServer();
  int port() const { return port_; }
  /** Waits up to \p timeout_s [s] for a client; null when none came. */
  std::unique_ptr<IgtlConnection> accept(double timeout_s);

 private:
  class Listener;
  std::unique_ptr<Listener> listener_;
  int port_ = 0;
};

}  // namespace usvs
