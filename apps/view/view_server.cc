// civetweb only in this file (its header is C, light; the library is linked only here). Without
// libcivetweb-dev at configure time the server is left out and its constructor says so.
#include "apps/view/view_server.h"

#include <cctype>
#include <cstdlib>
#include <stdexcept>

namespace tofslam::view {

std::string ViewServerOptions::Validate() const {
  if (host.empty()) return "host must not be empty";
  if (port < 0 || port > 65535) return "port must be in [0, 65535]";
  if (max_clients < 1 || max_clients > 256) return "max_clients must be in [1, 256]";
  if (request_timeout_ms < 100) return "request_timeout_ms must be >= 100";
  if (websocket_timeout_ms < 100) return "websocket_timeout_ms must be >= 100";
  // It travels in a URL, a cookie and a header: URL-safe characters only.
  if (token.size() > 128) return "token must be at most 128 characters";
  for (char ch : token) {
    if (!std::isalnum(static_cast<unsigned char>(ch)) && ch != '-' && ch != '_' && ch != '.' &&
        ch != '~') {
      return "token may only use letters, digits and - _ . ~";
    }
  }
  return {};
}

void ParseServeSpec(const std::string& spec, ViewServerOptions* options) {
  const size_t colon = spec.rfind(':');
  const std::string port = colon == std::string::npos ? spec : spec.substr(colon + 1);
  if (colon != std::string::npos) {
    options->host = spec.substr(0, colon);
    if (options->host.size() > 2 && options->host.front() == '[' && options->host.back() == ']') {
      options->host = options->host.substr(1, options->host.size() - 2);
    }
    if (options->host.empty()) throw std::invalid_argument("--serve " + spec + ": empty host");
  }
  char* end = nullptr;
  const long p = std::strtol(port.c_str(), &end, 10);
  if (port.empty() || *end != '\0' || p < 0 || p > 65535) {
    throw std::invalid_argument("--serve " + spec + ": port must be a number in [0, 65535]");
  }
  options->port = static_cast<int>(p);
}

std::string TokenFromFlagOrEnv(const std::string& flag_value) {
  if (!flag_value.empty()) return flag_value;
  const char* env = std::getenv("TOFSLAM_VIEW_TOKEN");
  return env ? std::string(env) : std::string();
}

}  // namespace tofslam::view

#if !TOFSLAM_HAVE_CIVETWEB

namespace tofslam::view {

bool ViewServerAvailable() { return false; }
struct ViewServer::Impl {};
ViewServer::ViewServer(ViewHub*, const ViewServerOptions&) {
  throw std::runtime_error(
      "this build has no view server (libcivetweb-dev was not found at "
      "configure time; scripts/setup.sh installs it)");
}
ViewServer::~ViewServer() = default;
int ViewServer::port() const { return 0; }
std::string ViewServer::url() const { return {}; }

}  // namespace tofslam::view

#else

#include <arpa/inet.h>
#include <civetweb.h>
#include <dlfcn.h>
#include <pthread.h>

#include <atomic>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>
#include <thread>

// Debian's libcivetweb is built with USE_STACK_SIZE=102400: its worker threads get 100 KB stacks,
// and glibc carves every loaded library's static TLS out of a thread's stack (glibc bug 11787).
// slam_live loads Ceres' dependencies (libmetis, libglog: ~64 KB of TLS), which leaves civetweb
// too little stack: it crashed in the WebSocket handshake. This executable-level definition
// interposes on civetweb's call (ELF symbol interposition) and raises small stack requests to
// 1 MB; larger requests, and every other caller's, are passed on unchanged.
extern "C" int pthread_attr_setstacksize(pthread_attr_t* attr, size_t size) {
  using Fn = int (*)(pthread_attr_t*, size_t);
  static const Fn real = reinterpret_cast<Fn>(dlsym(RTLD_NEXT, "pthread_attr_setstacksize"));
  constexpr size_t kMinStackBytes = size_t{1} << 20;
  return real(attr, size < kMinStackBytes ? kMinStackBytes : size);
}

namespace tofslam::view {

bool ViewServerAvailable() { return true; }

namespace {

bool IsLoopback(const std::string& host) {
  if (host == "localhost") return true;
  in_addr a4{};
  if (inet_pton(AF_INET, host.c_str(), &a4) == 1) return (ntohl(a4.s_addr) >> 24) == 127;
  return host == "::1" || host == "[::1]";
}

// Constant-time comparison: the time taken says nothing about how much of a guess was right.
bool SameToken(const std::string& a, const std::string& b) {
  unsigned diff = a.size() != b.size();
  for (size_t i = 0; i < a.size() && i < b.size(); ++i) {
    diff |= static_cast<unsigned char>(a[i]) ^ static_cast<unsigned char>(b[i]);
  }
  return diff == 0;
}

std::string ReadFileOrThrow(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw std::runtime_error("view server: cannot read " + path);
  std::ostringstream s;
  s << f.rdbuf();
  return s.str();
}

struct StaticFile {
  std::string mime;
  std::string body;
};

// One WebSocket client: its hub queue and the thread writing it to the connection.
struct WsClient {
  int hub_id = 0;
  std::atomic<bool> stop{false};
  std::thread writer;
};

}  // namespace

struct ViewServer::Impl {
  ViewHub* hub = nullptr;
  ViewServerOptions options;
  std::map<std::string, StaticFile> files;  // URI -> content: the only paths served
  mg_context* ctx = nullptr;
  std::atomic<int> ws_clients{0};
  // Set once the WebSocket handler is registered: civetweb listens from mg_start on, and an
  // upgrade that came before the handler would get a 404 without a status line.
  std::atomic<bool> ws_ready{false};
  int port = 0;

  bool Authorized(mg_connection* conn) const;
  int HandleRequest(mg_connection* conn);
  void WriterLoop(mg_connection* conn, WsClient* client);
};

bool ViewServer::Impl::Authorized(mg_connection* conn) const {
  if (options.token.empty()) return true;
  const mg_request_info* ri = mg_get_request_info(conn);
  char value[256];
  if (ri->query_string &&
      mg_get_var(ri->query_string, std::strlen(ri->query_string), "token", value, sizeof(value)) >=
          0 &&
      SameToken(value, options.token)) {
    return true;
  }
  const char* cookie = mg_get_header(conn, "Cookie");
  if (cookie && mg_get_cookie(cookie, "tofslam_token", value, sizeof(value)) >= 0 &&
      SameToken(value, options.token)) {
    return true;
  }
  const char* auth = mg_get_header(conn, "Authorization");
  return auth && std::strncmp(auth, "Bearer ", 7) == 0 && SameToken(auth + 7, options.token);
}

// Every request, WebSocket upgrades included, comes here first (begin_request): the token is
// checked, /ws goes on to the WebSocket handler, a listed file is served, anything else is 404.
int ViewServer::Impl::HandleRequest(mg_connection* conn) {
  const mg_request_info* ri = mg_get_request_info(conn);
  if (!Authorized(conn)) {
    // A constant response written as is: civetweb's mg_send_http_error and response-header
    // functions leave out the status line and headers when the request asks for a WebSocket
    // upgrade (it already treats the connection as a WebSocket).
    static const char kUnauthorized[] =
        "HTTP/1.1 401 Unauthorized\r\nContent-Type: text/plain\r\nContent-Length: 22\r\n"
        "Connection: close\r\n\r\naccess token required\n";
    mg_write(conn, kUnauthorized, sizeof(kUnauthorized) - 1);
    return 401;
  }
  const std::string uri = ri->local_uri_raw ? ri->local_uri_raw : "";
  if (uri == "/ws") {
    // A client as quick as the server's start waits (a worker thread) for the handler.
    for (int i = 0; i < 5000 && !ws_ready.load(); ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    return 0;
  }
  if (std::strcmp(ri->request_method, "GET") != 0 && std::strcmp(ri->request_method, "HEAD") != 0) {
    mg_send_http_error(conn, 405, "%s", "read-only server: GET only");
    return 405;
  }
  const auto it = files.find(uri);
  if (it == files.end()) {
    mg_send_http_error(conn, 404, "%s", "not found");
    return 404;
  }
  mg_response_header_start(conn, 200);
  mg_response_header_add(conn, "Content-Type", it->second.mime.c_str(), -1);
  mg_response_header_add(conn, "Content-Length", std::to_string(it->second.body.size()).c_str(),
                         -1);
  mg_response_header_add(conn, "Cache-Control", "no-store", -1);
  mg_response_header_add(conn, "X-Content-Type-Options", "nosniff", -1);
  mg_response_header_add(
      conn, "Content-Security-Policy",
      "default-src 'self'; img-src 'self' blob:; connect-src 'self' ws: wss:", -1);
  if (!options.token.empty()) {
    // The page's scripts and its WebSocket then carry the token without it in every URL.
    const std::string cookie =
        "tofslam_token=" + options.token + "; Path=/; HttpOnly; SameSite=Strict";
    mg_response_header_add(conn, "Set-Cookie", cookie.c_str(), -1);
  }
  mg_response_header_send(conn);
  if (std::strcmp(ri->request_method, "GET") == 0) {
    mg_write(conn, it->second.body.data(), it->second.body.size());
  }
  return 200;
}

void ViewServer::Impl::WriterLoop(mg_connection* conn, WsClient* client) {
  ViewMessage m;
  while (!client->stop.load()) {
    if (!hub->Next(client->hub_id, 0.2, &m)) {
      if (hub->IsShutdown()) break;
      continue;
    }
    const int opcode = m.binary ? MG_WEBSOCKET_OPCODE_BINARY : MG_WEBSOCKET_OPCODE_TEXT;
    if (mg_websocket_write(conn, opcode, m.data->data(), m.data->size()) <= 0) break;
  }
}

namespace {

ViewServer::Impl* ImplOf(const mg_connection* conn) {
  return static_cast<ViewServer::Impl*>(mg_get_user_data(mg_get_context(conn)));
}

int OnBeginRequest(mg_connection* conn) { return ImplOf(conn)->HandleRequest(conn); }

int OnLogMessage(const mg_connection*, const char*) { return 1; }  // per-client errors: quiet

// An accepted client gets its WsClient here; the close handler releases it (and only then
// counts the client out, so refused connections are never counted).
int OnWsConnect(const mg_connection* conn, void*) {
  ViewServer::Impl* impl = ImplOf(conn);
  if (impl->ws_clients.fetch_add(1) >= impl->options.max_clients) {
    impl->ws_clients.fetch_sub(1);
    return 1;  // refused: civetweb closes the connection
  }
  mg_set_user_connection_data(conn, new WsClient);
  return 0;
}

void OnWsReady(mg_connection* conn, void*) {
  ViewServer::Impl* impl = ImplOf(conn);
  auto* client = static_cast<WsClient*>(mg_get_user_connection_data(conn));
  client->hub_id = impl->hub->AddClient();
  client->writer = std::thread([impl, conn, client] { impl->WriterLoop(conn, client); });
}

// Clients have nothing to say (read-only); text or binary from them is ignored.
int OnWsData(mg_connection*, int, char*, size_t, void*) { return 1; }

void OnWsClose(const mg_connection* conn, void*) {
  ViewServer::Impl* impl = ImplOf(conn);
  auto* client = static_cast<WsClient*>(mg_get_user_connection_data(conn));
  if (client != nullptr) {
    client->stop.store(true);
    if (client->writer.joinable()) client->writer.join();
    if (client->hub_id != 0) impl->hub->RemoveClient(client->hub_id);
    delete client;
    mg_set_user_connection_data(conn, nullptr);
    impl->ws_clients.fetch_sub(1);
  }
}

}  // namespace

ViewServer::ViewServer(ViewHub* hub, const ViewServerOptions& options)
    : impl_(std::make_unique<Impl>()) {
  const std::string error = options.Validate();
  if (!error.empty()) throw std::invalid_argument("view server: " + error);
  if (!IsLoopback(options.host) && options.token.empty()) {
    throw std::invalid_argument("view server: binding to " + options.host +
                                " needs an access token (--token or TOFSLAM_VIEW_TOKEN)");
  }
  impl_->hub = hub;
  impl_->options = options;
  const std::string web = TOFSLAM_VIEW_WEB_DIR, three = TOFSLAM_THREE_JS_DIR;
  impl_->files["/"] = {"text/html; charset=utf-8", ReadFileOrThrow(web + "/index.html")};
  impl_->files["/view.js"] = {"text/javascript", ReadFileOrThrow(web + "/view.js")};
  impl_->files["/view.css"] = {"text/css", ReadFileOrThrow(web + "/view.css")};
  impl_->files["/three.min.js"] = {"text/javascript", ReadFileOrThrow(three + "/three.min.js")};
  impl_->files["/OrbitControls.js"] = {
      "text/javascript", ReadFileOrThrow(three + "/examples/js/controls/OrbitControls.js")};

  mg_init_library(0);
  const std::string host =
      options.host.find(':') != std::string::npos ? "[" + options.host + "]" : options.host;
  const std::string ports = host + ":" + std::to_string(options.port);
  // Worker threads: one per WebSocket client (civetweb reads it there) plus some for HTTP.
  const std::string threads = std::to_string(options.max_clients + 8);
  const std::string request_timeout = std::to_string(options.request_timeout_ms);
  const std::string ws_timeout = std::to_string(options.websocket_timeout_ms);
  const char* civet_options[] = {"listening_ports",
                                 ports.c_str(),
                                 "num_threads",
                                 threads.c_str(),
                                 "request_timeout_ms",
                                 request_timeout.c_str(),
                                 "websocket_timeout_ms",
                                 ws_timeout.c_str(),
                                 "enable_websocket_ping_pong",
                                 "yes",
                                 "max_request_size",
                                 "16384",
                                 "enable_directory_listing",
                                 "no",
                                 nullptr};
  mg_callbacks callbacks{};
  callbacks.begin_request = OnBeginRequest;
  callbacks.log_message = OnLogMessage;
  impl_->ctx = mg_start(&callbacks, impl_.get(), civet_options);
  if (impl_->ctx == nullptr) {
    throw std::runtime_error("view server: cannot listen on " + ports);
  }
  mg_set_websocket_handler(impl_->ctx, "/ws", OnWsConnect, OnWsReady, OnWsData, OnWsClose, nullptr);
  impl_->ws_ready.store(true);
  mg_server_port bound[4];
  const int n = mg_get_server_ports(impl_->ctx, 4, bound);
  impl_->port = n > 0 ? bound[0].port : options.port;
}

ViewServer::~ViewServer() {
  impl_->hub->Shutdown();  // writer threads return from Next at once
  mg_stop(impl_->ctx);     // closes every connection (close handlers join their writers)
}

int ViewServer::port() const { return impl_->port; }

std::string ViewServer::url() const {
  const std::string host = impl_->options.host.find(':') != std::string::npos
                               ? "[" + impl_->options.host + "]"
                               : impl_->options.host;
  std::string u = "http://" + host + ":" + std::to_string(impl_->port) + "/";
  if (!impl_->options.token.empty()) u += "?token=" + impl_->options.token;
  return u;
}

}  // namespace tofslam::view

#endif  // TOFSLAM_HAVE_CIVETWEB
