// HTTP + WebSocket transport of the live view (civetweb, Debian's libcivetweb-dev): serves the
// page and three.js from memory (a fixed list of files, so no path reaches the file system) and
// streams a ViewHub to each WebSocket client at /ws from its own writer thread. Read-only: no
// request changes any state. Any bind address other than loopback requires an access token,
// checked on every request and WebSocket upgrade (query `token=`, cookie or Bearer header).
#pragma once

#include <memory>
#include <string>

#include "apps/view/view_hub.h"

namespace tofslam::view {

struct ViewServerOptions {
  std::string host = "127.0.0.1";
  int port = 8080;                   // 0: any free port (see ViewServer::port())
  std::string token;                 // required when host is not a loopback address
  int max_clients = 16;              // WebSocket clients at once; more are refused
  int request_timeout_ms = 10000;    // HTTP read/write timeout (slow senders are cut off)
  int websocket_timeout_ms = 30000;  // a WebSocket write blocked this long closes the client

  std::string Validate() const;  // empty when valid, else names the first bad field
};

// "[HOST:]PORT" -> host and port of `options` (host defaults to 127.0.0.1). Throws
// std::invalid_argument naming the bad part.
void ParseServeSpec(const std::string& spec, ViewServerOptions* options);
// The token from `flag_value`, else from the environment variable TOFSLAM_VIEW_TOKEN.
std::string TokenFromFlagOrEnv(const std::string& flag_value);
// Whether this build has the server (libcivetweb-dev found at configure time).
bool ViewServerAvailable();

class ViewServer {
 public:
  // Starts listening; throws std::runtime_error (bind failure, missing web files, no token for a
  // non-loopback host, no server in this build).
  ViewServer(ViewHub* hub, const ViewServerOptions& options);
  ~ViewServer();  // stops: closes every client, joins every thread
  ViewServer(const ViewServer&) = delete;
  ViewServer& operator=(const ViewServer&) = delete;

  int port() const;         // the bound port
  std::string url() const;  // http://host:port/ (with ?token=... when a token is set)

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace tofslam::view
