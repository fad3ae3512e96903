// eostab serve: the HTTP layer (eostab/serve/server.hpp). The connections are
// read by the front (src/serve/front.hpp: deadlines, caps, every body limit,
// a worker pool slow clients cannot hold); cpp-httplib parses each complete
// request from memory and writes its response to memory; every request goes
// through dispatch(): the Host and Origin checks, the route table (404, 405),
// the Content-Type check (415), then the handler, whose exceptions become JSON
// errors with their status.
#include "eostab/serve/server.hpp"
#include "eostab/serve/frequency.hpp"
#include "eostab/serve/tuner.hpp"

#include <netinet/in.h>
#include <sys/socket.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <functional>
#include <cerrno>
#include <cstring>
#include <thread>

#include <httplib.h>

#include "eostab/version.hpp"
#include "eostab/serve/assets.hpp"
#include "eostab/serve/session.hpp"
#include "front.hpp"

namespace eostab::serve {

namespace {

using nlohmann::json;

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

const char* reason(int status) {
  switch (status) {
    case 400: return "bad request";
    case 403: return "forbidden";
    case 404: return "not found";
    case 405: return "method not allowed";
    case 408: return "request timeout";
    case 413: return "payload too large";
    case 414: return "URI too long";
    case 415: return "unsupported media type";
    case 500: return "internal error";
    case 503: return "busy";
    default: return "error";
  }
}

void send_json(httplib::Response& res, int status, const std::string& body) {
  res.status = status;
  res.set_header("Cache-Control", "no-store");
  res.set_content(body, "application/json");
}

void send_error(httplib::Response& res, const ApiError& e) {
  send_json(res, e.status(), e.body().dump(-1, ' ', false, json::error_handler_t::replace));
}

double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

/// A Stream over one request in memory and its response, for Engine.
class MemoryStream : public httplib::Stream {
 public:
  MemoryStream(const std::string& request, const detail::Peer& peer) : in_(request), peer_(peer) {}
  bool is_readable() const override { return pos_ < in_.size(); }
  bool is_writable() const override { return true; }
  ssize_t read(char* ptr, size_t size) override {
    const std::size_t n = std::min(size, in_.size() - pos_);
    std::memcpy(ptr, in_.data() + pos_, n);
    pos_ += n;
    return static_cast<ssize_t>(n);
  }
  ssize_t write(const char* ptr, size_t size) override {
    out_.append(ptr, size);
    return static_cast<ssize_t>(size);
  }
  void get_remote_ip_and_port(std::string& ip, int& port) const override {
    ip = peer_.ip;
    port = peer_.port;
  }
  void get_local_ip_and_port(std::string& ip, int& port) const override {
    ip = peer_.local_ip;
    port = peer_.local_port;
  }
  /// No socket: the front owns it (cpp-httplib only compares it with FD_SETSIZE).
  socket_t socket() const override { return INVALID_SOCKET; }
  std::string take() { return std::move(out_); }

 private:
  const std::string& in_;
  std::size_t pos_{0};
  const detail::Peer& peer_;
  std::string out_;
};

const std::vector<std::pair<std::string, std::string>>& security_headers() {
  static const std::vector<std::pair<std::string, std::string>> h{
      {"X-Content-Type-Options", "nosniff"},
      {"Referrer-Policy", "no-referrer"},
      {"X-Frame-Options", "DENY"},
      {"Cross-Origin-Resource-Policy", "same-origin"},
      {"Cross-Origin-Opener-Policy", "same-origin"},
      {"Content-Security-Policy",
       "default-src 'self'; img-src 'self' data: blob:; style-src 'self'; connect-src 'self'; "
       "object-src 'none'; base-uri 'none'; form-action 'none'; frame-ancestors 'none'"}};
  return h;
}

}  // namespace

namespace detail {
/// cpp-httplib's server without its sockets: process_request() (protected)
/// reads one request from a Stream and writes the response to it.
class Engine : public httplib::Server {
 public:
  using httplib::Server::process_request;
};
}  // namespace detail

struct Server::Impl {
  struct Route {
    std::string method;  ///< "GET" (also answers HEAD) or "POST"
    std::string path;    ///< exact
    bool json_body;      ///< requires Content-Type: application/json
    std::function<void(const httplib::Request&, httplib::Response&)> handle;
  };

  explicit Impl(ServerOptions o)
      : options(std::move(o)),
        gate(options.max_simulations != 0 ? options.max_simulations
                                          : std::max(1u, std::thread::hardware_concurrency()),
             options.max_clients) {}

  ServerOptions options;
  SimulationGate gate;
  std::vector<Route> routes;
  detail::Engine http;
  std::unique_ptr<detail::Front> front;
  std::atomic<int> bound_port{0};
  bool started{false};
  bool stopped{false};

  [[nodiscard]] std::vector<std::string> hosts() const {
    const std::string p = std::to_string(bound_port.load());
    if (options.host == "::1") return {"[::1]:" + p, "localhost:" + p};
    return {"127.0.0.1:" + p, "localhost:" + p};
  }

  void add_routes();
  void configure();
  /// One complete request (as the front frames it) to its response bytes.
  std::string handle(const std::string& request, const detail::Peer& peer, bool& close);
  void dispatch(const httplib::Request& req, httplib::Response& res);
  void simulate(const httplib::Request& req, httplib::Response& res);
  void frequency(const httplib::Request& req, httplib::Response& res);
};

void Server::Impl::add_routes() {
  for (const Asset& a : page_assets()) {
    const std::string type(a.content_type);
    const std::string_view bytes = a.bytes;
    routes.push_back({"GET", std::string(a.path), false, [type, bytes](const httplib::Request&, httplib::Response& res) {
                        res.set_header("Cache-Control", "no-cache");
                        res.set_content(bytes.data(), bytes.size(), type.c_str());
                      }});
  }
  routes.push_back({"GET", "/api/schema", false, [this](const httplib::Request&, httplib::Response& res) {
                      send_json(res, 200, schema_json(options.limits).dump());
                    }});
  routes.push_back({"GET", "/api/scenarios", false, [this](const httplib::Request&, httplib::Response& res) {
                      json examples = json::array();
                      for (const Asset& e : example_scenarios())
                        examples.push_back({{"source", e.path}, {"text", e.bytes}});
                      const ScenarioInput& s = options.startup;
                      send_json(res, 200,
                                json{{"startup", {{"source", s.source}, {"text", s.text}, {"overrides", s.overrides}}},
                                     {"examples", std::move(examples)}}
                                    .dump(-1, ' ', false, json::error_handler_t::replace));
                    }});
  routes.push_back({"GET", "/api/status", false, [this](const httplib::Request&, httplib::Response& res) {
                      send_json(res, 200,
                                json{{"version", eostab::version()},
                                     {"running", gate.running()},
                                     {"waiting", gate.waiting()},
                                     {"max_simulations", gate.max_running()},
                                     {"clients", gate.clients()},
                                     {"max_clients", options.max_clients}}
                                    .dump());
                    }});
  routes.push_back({"POST", "/api/parameters", true, [this](const httplib::Request& req, httplib::Response& res) {
                      const ScenarioInput in = parse_scenario_input(parse_body(req.body), options.limits);
                      // The overrides too, as /api/simulate reads them: a value simulate would
                      // refuse ("name=a\nb") is refused here with the same 400, not shown.
                      (void)load_checked(in, options.limits);
                      send_json(res, 200,
                                parameters_json(in, options.limits).dump(-1, ' ', false, json::error_handler_t::replace));
                    }});
  routes.push_back({"POST", "/api/simulate", true,
                    [this](const httplib::Request& req, httplib::Response& res) { simulate(req, res); }});
  routes.push_back({"POST", "/api/tuner", true, [this](const httplib::Request& req, httplib::Response& res) {
                      send_json(res, 200,
                                tuner_json(parse_body(req.body), options.limits)
                                    .dump(-1, ' ', false, json::error_handler_t::replace));
                    }});
  routes.push_back({"POST", "/api/frequency", true,
                    [this](const httplib::Request& req, httplib::Response& res) { frequency(req, res); }});
  routes.push_back({"POST", "/api/frequency-margins", true, [](const httplib::Request& req, httplib::Response& res) {
                      send_json(res, 200,
                                frequency_margins_json(parse_body(req.body))
                                    .dump(-1, ' ', false, json::error_handler_t::replace));
                    }});
  routes.push_back({"POST", "/api/export", true, [this](const httplib::Request& req, httplib::Response& res) {
                      const ScenarioInput in = parse_scenario_input(parse_body(req.body), options.limits);
                      send_json(res, 200,
                                export_json(in, options.limits).dump(-1, ' ', false, json::error_handler_t::replace));
                    }});
}

/// One point of the frequency tab: simulated under the same limit as a run
/// (an anonymous turn of the gate: no queue, counted against --max-simulations).
void Server::Impl::frequency(const httplib::Request& req, httplib::Response& res) {
  const json body = parse_body(req.body);
  const SimulationGate::Decision d = gate.enter("", 0);
  if (d.outcome == SimulationGate::Outcome::kBusy) {
    res.set_header("Retry-After", "1");
    throw ApiError(503, "busy: " + d.reason + "; retry later");
  }
  struct Leave {
    SimulationGate& g;
    ~Leave() { g.leave(""); }
  } leave{gate};
  send_json(res, 200, frequency_point_json(body, options.limits).dump(-1, ' ', false, json::error_handler_t::replace));
}

void Server::Impl::simulate(const httplib::Request& req, httplib::Response& res) {
  const auto t_start = std::chrono::steady_clock::now();
  const json body = parse_body(req.body);
  SimulateRequest r = parse_simulate_request(body, options.limits);
  // "format" in the body wins; else `Accept: application/octet-stream` asks for the binary answer.
  if (!body.contains("format")) {
    const std::string accept = lower(req.get_header_value("Accept"));
    if (accept.rfind("application/octet-stream", 0) == 0) r.format = Format::kBinary;
  }
  // A bad value is answered at once, without waiting for a turn.
  const Scenario checked = load_checked(r.scenario, options.limits);
  const Scenario sc = r.preview ? preview_scenario(checked) : checked;
  const SimulationGate::Lane lane = r.preview     ? SimulationGate::Lane::kPreview
                                    : r.lookahead ? SimulationGate::Lane::kAhead
                                                  : SimulationGate::Lane::kExact;
  const SimulationGate::Decision d = gate.enter(r.client, r.seq, lane);
  if (d.outcome == SimulationGate::Outcome::kBusy) {
    res.set_header("Retry-After", "1");
    throw ApiError(503, "busy: " + d.reason + "; retry later", {{"seq", r.seq}});
  }
  if (d.outcome != SimulationGate::Outcome::kRun)
    throw ApiError(409, d.reason,
                   {{"seq", r.seq},
                    {"newest_seq", d.newest_seq},
                    {"superseded", d.outcome == SimulationGate::Outcome::kSuperseded}});
  struct Leave {
    SimulationGate& g;
    const std::string& client;
    SimulationGate::Lane lane;
    ~Leave() { g.leave(client, lane); }
  } leave{gate, r.client, lane};
  const double waited_ms = ms_since(t_start);
  const auto t_run = std::chrono::steady_clock::now();
  std::vector<std::string> reused;
  const PageRun run = run_with_reuse(sc, r.scenario, gate.cache(r.client, lane), 0, &reused,
                                     r.lookahead ? Keep::kAhead : Keep::kLast,
                                     r.preview ? MetricsMode::kSkip : MetricsMode::kCompute);
  const double simulate_ms = ms_since(t_run);
  const json timing{{"wait", waited_ms}, {"simulate", simulate_ms}};
  if (r.lookahead) {
    // Kept for a revisit; nothing to draw.
    json simulated = json::array();
    for (const auto& c : run.runs)
      if (std::find(reused.begin(), reused.end(), c->result.controller) == reused.end())
        simulated.push_back(c->result.controller);
    send_json(res, 200,
              json{{"seq", r.seq}, {"lookahead", true}, {"simulated", simulated}, {"reused", reused}, {"timing_ms", timing}}
                  .dump(-1, ' ', false, json::error_handler_t::replace));
    return;
  }
  const json extra{{"reused", reused}, {"timing_ms", timing}};
  const auto t_json = std::chrono::steady_clock::now();
  std::string text = simulate_response(run, r, extra);
  // The same figures for the browser's network panel (and the load test).
  res.set_header("Server-Timing", "wait;dur=" + std::to_string(waited_ms) + ", sim;dur=" +
                                      std::to_string(simulate_ms) + ", json;dur=" + std::to_string(ms_since(t_json)));
  if (r.format == Format::kBinary) {
    res.status = 200;
    res.set_header("Cache-Control", "no-store");
    res.set_content(text, "application/octet-stream");
    return;
  }
  send_json(res, 200, text);
}

void Server::Impl::dispatch(const httplib::Request& req, httplib::Response& res) {
  // No compressed responses (see handle()): the Request is cpp-httplib's own
  // non-const object, handed to handlers as const.
  const_cast<httplib::Request&>(req).headers.erase("Accept-Encoding");
  // DNS rebinding: a page of another site that resolves its name to 127.0.0.1
  // still sends its own name as Host.
  const std::vector<std::string> allowed = hosts();
  // Exactly one Host (RFC 9112, 3.2): with two, a proxy and this server may
  // each read another one.
  if (req.get_header_value_count("Host") > 1)
    throw ApiError(400, "more than one Host header (" + std::to_string(req.get_header_value_count("Host")) +
                            "): a request names one host");
  const std::string host = lower(req.get_header_value("Host"));
  if (std::find(allowed.begin(), allowed.end(), host) == allowed.end())
    throw ApiError(403, "Host \"" + req.get_header_value("Host") + "\" is not this server (expected " + allowed[0] +
                            "): eostab serve answers loopback names only");
  // Another origin's page may send requests, but never gets an answer (and no CORS headers).
  if (req.has_header("Origin")) {
    const std::string origin = lower(req.get_header_value("Origin"));
    bool same = false;
    for (const std::string& h : allowed) same = same || origin == "http://" + h;
    if (!same) throw ApiError(403, "Origin \"" + req.get_header_value("Origin") + "\" is not this server's");
  }
  const std::string method = req.method == "HEAD" ? "GET" : req.method;
  const Route* route = nullptr;
  std::string allow;
  for (const Route& r : routes) {
    if (r.path != req.path) continue;
    allow += (allow.empty() ? "" : ", ") + r.method;
    if (r.method == method) route = &r;
  }
  if (allow.empty()) throw ApiError(404, "no such resource: " + req.path);
  if (route == nullptr) {
    res.set_header("Allow", allow);
    throw ApiError(405, req.method + " is not allowed on " + req.path + " (allowed: " + allow + ")");
  }
  if (route->json_body) {
    const std::string type = req.get_header_value("Content-Type");
    std::string media = lower(type.substr(0, type.find(';')));
    media.erase(media.find_last_not_of(" \t") + 1);
    if (media != "application/json")
      throw ApiError(415, "expected Content-Type: application/json (got \"" + type + "\")");
  }
  route->handle(req, res);
}

Server::Server(ServerOptions options) : impl_(std::make_unique<Impl>(std::move(options))) { impl_->configure(); }

Server::~Server() { stop(); }

void Server::Impl::configure() {
  detail::Engine& h = http;
  h.set_payload_max_length(options.limits.max_body_bytes);  // the front has applied it already
  h.set_keep_alive_timeout(options.keep_alive_timeout_s);   // what the Keep-Alive header announces
  h.set_keep_alive_max_count(1000);
  httplib::Headers defaults;
  for (const auto& [k, v] : security_headers()) defaults.emplace(k, v);
  h.set_default_headers(defaults);
  const auto handler = [this](const httplib::Request& req, httplib::Response& res) {
    try {
      dispatch(req, res);
    } catch (const ApiError& e) {
      send_error(res, e);
    } catch (const ScenarioError& e) {
      send_error(res, scenario_error(e));
    } catch (const std::exception& e) {
      send_error(res, ApiError(500, std::string("internal error: ") + e.what()));
    }
  };
  // Every method and path reaches dispatch(), which owns the route table.
  h.Get(".*", handler);
  h.Post(".*", handler);
  h.Put(".*", handler);
  h.Patch(".*", handler);
  h.Delete(".*", handler);
  h.Options(".*", handler);
  // Errors cpp-httplib answers itself (400 for a bad request line, 414) get a JSON body too.
  h.set_error_handler(httplib::Server::HandlerWithResponse([](const httplib::Request&, httplib::Response& res) {
    if (!res.body.empty()) return httplib::Server::HandlerResponse::Unhandled;
    std::string msg = reason(res.status);
    if (res.status == 413) msg = "payload too large: the request body exceeds the limit (--max-body)";
    send_json(res, res.status, json{{"error", msg}, {"status", res.status}}.dump());
    return httplib::Server::HandlerResponse::Handled;
  }));
  h.set_exception_handler([](const httplib::Request&, httplib::Response& res, std::exception_ptr ep) {
    std::string what = "unknown exception";
    try {
      if (ep) std::rethrow_exception(ep);
    } catch (const std::exception& e) {
      what = e.what();
    } catch (...) {
    }
    send_error(res, ApiError(500, "internal error: " + what));
  });
  add_routes();
}

std::string Server::Impl::handle(const std::string& request, const detail::Peer& peer, bool& close) {
  // No compression: Debian's cpp-httplib is built with Brotli and compresses
  // every JSON or text response for a browser that accepts "br", at quality 11
  // (about 2 s for a 300 kB simulation answer on this machine); on loopback
  // that only costs. cpp-httplib 0.11 has no switch for it, and it picks the
  // encoding from the request's Accept-Encoding after the handler, so
  // dispatch() drops the header.
  MemoryStream strm(request, peer);
  bool connection_closed = false;
  const bool ok = http.process_request(strm, close, connection_closed, nullptr);
  close = close || connection_closed || !ok;
  return strm.take();
}

std::string Server::respond(const std::string& raw_request) {
  detail::RequestReader reader(
      {std::max<std::size_t>(64 * 1024, 1), impl_->options.limits.max_body_bytes});
  std::string in = raw_request;
  reader.feed(in);
  if (reader.state() != detail::RequestReader::State::kDone && reader.state() != detail::RequestReader::State::kError)
    reader.finish_input();
  if (reader.state() == detail::RequestReader::State::kError)
    return detail::error_response(reader.error_status(), reader.error_message(), security_headers());
  if (reader.state() != detail::RequestReader::State::kDone)
    return detail::error_response(400, "empty request", security_headers());
  bool close = true;
  const detail::Peer peer{"127.0.0.1", 40000, "127.0.0.1", impl_->bound_port.load()};
  return impl_->handle(reader.take_request(), peer, close);
}

void Server::start() {
  Impl& m = *impl_;
  if (m.started) return;
  if (m.stopped) throw ServeError("a stopped server cannot be started again");
  if (m.options.host != "127.0.0.1" && m.options.host != "::1")
    throw ServeError("--host: expected 127.0.0.1 or ::1, a loopback address (got \"" + m.options.host + "\")");
  if (m.options.port < 0 || m.options.port > 65535)
    throw ServeError("--port: expected 0 (any free port) to 65535 (got " + std::to_string(m.options.port) + ")");
  detail::FrontOptions fo;
  fo.host = m.options.host;
  fo.port = m.options.port;
  fo.limits.max_body_bytes = m.options.limits.max_body_bytes;
  fo.head_timeout_s = m.options.read_timeout_s;
  fo.body_timeout_s = m.options.body_timeout_s;
  fo.idle_timeout_s = m.options.keep_alive_timeout_s;
  fo.write_timeout_s = m.options.write_timeout_s;
  fo.max_connections = m.options.max_connections;
  fo.max_connections_per_client = m.options.max_connections_per_client;
  fo.workers = std::max(1u, m.options.http_threads);
  fo.headers = security_headers();
  m.front = std::make_unique<detail::Front>(
      fo, [&m](const std::string& request, const detail::Peer& peer, bool& close) { return m.handle(request, peer, close); });
  try {
    m.bound_port = m.front->start();
  } catch (const std::runtime_error& e) {
    m.front.reset();
    const std::string why = e.what();
    if (m.options.port == 0) throw ServeError("cannot listen on " + m.options.host + " (" + why + ")");
    const std::string where = m.options.host + ":" + std::to_string(m.options.port);
    if (why == std::strerror(EADDRINUSE))
      throw ServeError("cannot listen on " + where + " (in use? `--port 0` picks a free port)");
    throw ServeError("cannot listen on " + where + " (" + why + ")");
  }
  m.started = true;
}

void Server::stop() {
  if (!impl_ || !impl_->started) return;
  Impl& m = *impl_;
  m.gate.shutdown();  // waiting requests return 503 instead of holding their worker
  m.front->stop();    // closes the listening socket and idle or slow connections; joins the workers
  m.started = false;
  m.stopped = true;
}

int Server::port() const noexcept { return impl_->bound_port; }

std::string Server::url() const {
  const std::string p = std::to_string(impl_->bound_port.load());
  return impl_->options.host == "::1" ? "http://[::1]:" + p + "/" : "http://127.0.0.1:" + p + "/";
}

std::vector<std::string> Server::allowed_hosts() const { return impl_->hosts(); }

}  // namespace eostab::serve
