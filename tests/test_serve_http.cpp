// eostab serve over HTTP: the server started in-process on a free port and
// driven with cpp-httplib's client, one test per status code it can answer
// (docs/serve.md, "API"): 200, 400, 403, 404, 405, 409, 413, 415, 503.
#include <gtest/gtest.h>

#include "cli_harness.hpp"

#include <chrono>
#include <optional>
#include <thread>

#include <httplib.h>

#include "eostab/io/output.hpp"
#include "eostab/io/schema.hpp"
#include "eostab/serve/server.hpp"
#include "eostab/analysis/run_json.hpp"

using namespace eostab;
using namespace eostab::serve;
using nlohmann::json;

namespace {

/// A short scenario with two controllers (tests/data/small-step.toml).
const std::string kSmallScenario = eostab::testing::fixture("small-step.toml");

/// One controller for 100 s at 10 kHz: a million steps, long enough for a
/// second request to arrive while it runs.
const char* kLong = R"(name = "long"
duration_s = 100.0
[reference]
type = "step"
[simulation]
log_period_s = 0.01
[[controller]]
type = "smc"
c = 4.5
)";

class ServeHttp : public ::testing::Test {
 protected:
  void start(ServerOptions o = {}) {
    o.port = 0;
    o.startup = {kSmallScenario, "small.toml", {"controller.smc.c=5"}};
    server_ = std::make_unique<Server>(o);
    server_->start();
  }
  void SetUp() override {}
  void TearDown() override {
    if (server_) server_->stop();
  }
  [[nodiscard]] httplib::Client client() const {
    httplib::Client c("127.0.0.1", server_->port());
    c.set_read_timeout(120, 0);
    return c;
  }
  httplib::Result post(const json& body, const std::string& path = "/api/simulate") const {
    return client().Post(path.c_str(), body.dump(), "application/json");
  }
  [[nodiscard]] unsigned status_field(const char* name) const {
    const auto r = client().Get("/api/status");
    return r ? json::parse(r->body)[name].get<unsigned>() : 0u;
  }
  template <class Pred>
  static bool eventually(Pred p) {
    for (int i = 0; i < 20000; ++i) {
      if (p()) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    return false;
  }
  std::unique_ptr<Server> server_;
};

void expect_json_error(const httplib::Result& r, int status, const std::string& message_start) {
  ASSERT_TRUE(r) << "no response";
  EXPECT_EQ(r->status, status) << r->body;
  EXPECT_EQ(r->get_header_value("Content-Type"), "application/json");
  const json b = json::parse(r->body);
  EXPECT_EQ(b["status"], status);
  EXPECT_EQ(b["error"].get<std::string>().rfind(message_start, 0), 0u) << b["error"];
  EXPECT_FALSE(r->has_header("Access-Control-Allow-Origin"));
}

TEST_F(ServeHttp, ThePageAndTheReadRoutesAnswer200) {
  start();
  EXPECT_EQ(server_->url(), "http://127.0.0.1:" + std::to_string(server_->port()) + "/");
  const auto page = client().Get("/");
  ASSERT_TRUE(page);
  EXPECT_EQ(page->status, 200);
  EXPECT_EQ(page->get_header_value("Content-Type"), "text/html; charset=utf-8");
  EXPECT_NE(page->body.find("<script type=\"module\" src=\"/app.js\"></script>"), std::string::npos);
  EXPECT_EQ(page->get_header_value("Content-Security-Policy").rfind("default-src 'self'", 0), 0u);
  EXPECT_EQ(page->get_header_value("X-Frame-Options"), "DENY");
  const auto js = client().Get("/app.js");
  ASSERT_TRUE(js);
  EXPECT_EQ(js->status, 200);
  EXPECT_EQ(js->get_header_value("Content-Type"), "text/javascript; charset=utf-8");
  EXPECT_GT(js->body.size(), 10000u);
  const auto schema = client().Get("/api/schema");
  ASSERT_TRUE(schema);
  EXPECT_EQ(schema->status, 200);
  EXPECT_EQ(json::parse(schema->body)["sections"].size(), schema::sections().size());
  const auto sc = client().Get("/api/scenarios");
  ASSERT_TRUE(sc);
  const json s = json::parse(sc->body);
  EXPECT_EQ(s["startup"]["text"], kSmallScenario);
  EXPECT_EQ(s["startup"]["overrides"], json({"controller.smc.c=5"}));
  EXPECT_EQ(s["examples"].size(), 3u);
  const auto head = client().Head("/");
  ASSERT_TRUE(head);
  EXPECT_EQ(head->status, 200);
}

TEST_F(ServeHttp, SimulateAnswersTheLibrarysMetricsAndDecimatedTraces) {
  start();
  const std::vector<std::string> sets{"controller.i-nftsmc.F=5.5"};
  const auto r = post({{"scenario", kSmallScenario}, {"source", "small.toml"}, {"overrides", sets}, {"client", "t"},
                       {"seq", 9}, {"points", 100}});
  ASSERT_TRUE(r);
  ASSERT_EQ(r->status, 200) << r->body;
  EXPECT_TRUE(r->has_header("Server-Timing"));
  EXPECT_EQ(r->get_header_value("Cache-Control"), "no-store");
  const json b = json::parse(r->body);
  EXPECT_EQ(b["seq"], 9);
  // 501 logged samples onto 100 columns: 5 or 6 per column, two points each.
  EXPECT_EQ(b["t_s"].size(), 200u);
  EXPECT_EQ(b["reference_rad"].size(), 200u);
  const ScenarioRun lib = run_scenario(load_scenario_string(kSmallScenario, "small.toml", sets), 1);
  ASSERT_EQ(b["controllers"].size(), lib.runs.size());
  for (std::size_t i = 0; i < lib.runs.size(); ++i) {
    EXPECT_EQ(b["controllers"][i]["name"], lib.runs[i].result.controller);
    EXPECT_EQ(b["controllers"][i]["metrics"], metrics_json(lib.runs[i]));  // full precision, the same numbers
    EXPECT_EQ(b["controllers"][i]["theta_rad"].size(), 200u);
  }
  // The same request again: nothing simulated, the same answer.
  const auto again = post({{"scenario", kSmallScenario}, {"source", "small.toml"}, {"overrides", sets}, {"client", "t"},
                           {"seq", 10}, {"points", 100}});
  ASSERT_TRUE(again);
  const json a = json::parse(again->body);
  EXPECT_EQ(a["reused"], json({"i-nftsmc", "smc"}));
  EXPECT_EQ(a["controllers"], b["controllers"]);
  // Parameters and export answer too.
  const auto p = post({{"scenario", kSmallScenario}, {"source", "small.toml"}}, "/api/parameters");
  ASSERT_TRUE(p);
  EXPECT_EQ(p->status, 200);
  EXPECT_EQ(json::parse(p->body)["groups"][0]["id"], "controller.i-nftsmc");
  const auto x = post({{"scenario", kSmallScenario}, {"source", "small.toml"}, {"overrides", sets}}, "/api/export");
  ASSERT_TRUE(x);
  EXPECT_EQ(x->status, 200);
  EXPECT_NE(json::parse(x->body)["toml"].get<std::string>().find("F = 5.5"), std::string::npos);
}

TEST_F(ServeHttp, MalformedUnknownAndOutOfRangeAre400WithTheLocatedMessage) {
  start();
  expect_json_error(client().Post("/api/simulate", "{\"scenario\": ", "application/json"), 400,
                    "request body: malformed JSON: parse error at line 1, column 14");
  expect_json_error(post({{"scenario", kSmallScenario}, {"overide", json::array()}}), 400,
                    "request body: unknown key \"overide\"");
  expect_json_error(post({{"scenario", kSmallScenario}, {"overrides", {"controller.smc.cc=1"}}}), 400,
                    "--set controller.smc.cc=1: unknown key \"cc\" in [[controller]] type = \"smc\"; did you mean \"c\"?");
  const auto r = post({{"scenario", kSmallScenario}, {"source", "small.toml"}, {"overrides", {"controller.i-nftsmc.F=-1"}}});
  expect_json_error(r, 400, "--set controller.i-nftsmc.F=-1: controller.i-nftsmc.F: expected >= 0 (got -1)");
  EXPECT_EQ(json::parse(r->body)["set_key"], "controller.i-nftsmc.F");
  expect_json_error(post({{"scenario", "name = \"x\"\nduration_s = 1\n"}, {"source", "x.toml"}}, "/api/parameters"), 400,
                    "x.toml");
  // Nesting is bounded before a parser recurses: JSON arrays, TOML arrays, an override's value.
  expect_json_error(client().Post("/api/simulate", std::string(100000, '['), "application/json"), 400,
                    "request body: malformed JSON: nested deeper than 64 levels");
  expect_json_error(post({{"scenario", "a = " + std::string(100000, '[')}, {"source", "deep.toml"}}), 400,
                    "deep.toml:1:");
  expect_json_error(post({{"scenario", kSmallScenario}, {"overrides", {"controller.smc.c=" + std::string(1000, '[')}}}), 400,
                    "--set controller.smc.c=[");
}

TEST_F(ServeHttp, AForeignHostOrOriginIs403WithoutCorsHeaders) {
  start();
  const std::string port = std::to_string(server_->port());
  // DNS rebinding: the page of attacker.example, resolved to 127.0.0.1, sends its own name.
  expect_json_error(client().Get("/api/schema", {{"Host", "attacker.example:" + port}}), 403, "Host \"attacker.example:");
  expect_json_error(client().Get("/", {{"Host", "127.0.0.1:1"}}), 403, "Host \"127.0.0.1:1\"");
  // Another origin's script: refused, and no Access-Control-Allow-* to read anything.
  httplib::Client c = client();
  const auto cross = c.Post("/api/simulate", {{"Origin", "http://attacker.example"}}, json{{"scenario", kSmallScenario}}.dump(),
                            "application/json");
  expect_json_error(cross, 403, "Origin \"http://attacker.example\" is not this server's");
  const auto preflight = c.Options("/api/simulate", {{"Origin", "http://attacker.example"},
                                                     {"Access-Control-Request-Method", "POST"}});
  ASSERT_TRUE(preflight);
  EXPECT_EQ(preflight->status, 403);
  EXPECT_FALSE(preflight->has_header("Access-Control-Allow-Methods"));
  // The page's own origin, and localhost, are fine.
  for (const std::string& origin : {"http://127.0.0.1:" + port, "http://localhost:" + port}) {
    const auto own = c.Get("/api/schema", {{"Origin", origin}});
    ASSERT_TRUE(own);
    EXPECT_EQ(own->status, 200) << origin;
    EXPECT_FALSE(own->has_header("Access-Control-Allow-Origin"));
  }
  EXPECT_EQ(client().Get("/", {{"Host", "localhost:" + port}})->status, 200);
}

TEST_F(ServeHttp, UnknownPathIs404WrongMethodIs405) {
  start();
  expect_json_error(client().Get("/etc/passwd"), 404, "no such resource: /etc/passwd");
  expect_json_error(client().Get("/api/simulate"), 405, "GET is not allowed on /api/simulate (allowed: POST)");
  const auto del = client().Delete("/api/schema");
  expect_json_error(del, 405, "DELETE is not allowed on /api/schema");
  EXPECT_EQ(del->get_header_value("Allow"), "GET");
  const auto options = client().Options("/api/simulate");
  expect_json_error(options, 405, "OPTIONS is not allowed");
  EXPECT_FALSE(options->has_header("Access-Control-Allow-Methods"));
}

TEST_F(ServeHttp, ABodyOverTheLimitIs413AndNotJsonIs415) {
  ServerOptions o;
  o.limits.max_body_bytes = 4096;
  start(o);
  const std::string big = json{{"scenario", std::string(8000, '#')}}.dump();
  expect_json_error(client().Post("/api/simulate", big, "application/json"), 413, "payload too large");
  // The connection is still usable afterwards (a new one), and a body under the limit is read.
  expect_json_error(client().Post("/api/simulate", json{{"scenario", kSmallScenario}}.dump(), "text/plain"), 415,
                    "expected Content-Type: application/json (got \"text/plain\")");
  expect_json_error(client().Post("/api/simulate", "scenario=x", "application/x-www-form-urlencoded"), 415,
                    "expected Content-Type");
  const auto ok = client().Post("/api/simulate", json{{"scenario", kSmallScenario}}.dump(), "application/json; charset=utf-8");
  ASSERT_TRUE(ok);
  EXPECT_EQ(ok->status, 200);
}

TEST_F(ServeHttp, BeyondTheTotalOfSimulationsIs503) {
  ServerOptions o;
  o.max_simulations = 1;
  start(o);
  std::optional<httplib::Result> first;
  std::thread t([&] { first.emplace(post({{"scenario", kLong}, {"client", "a"}, {"seq", 1}})); });
  ASSERT_TRUE(eventually([&] { return status_field("running") == 1; }));
  const auto busy = post({{"scenario", kSmallScenario}, {"client", "b"}, {"seq", 1}});
  expect_json_error(busy, 503, "busy: 1 simulations are running (the limit)");
  EXPECT_EQ(busy->get_header_value("Retry-After"), "1");
  expect_json_error(post({{"scenario", kSmallScenario}}), 503, "busy");  // anonymous too
  t.join();
  ASSERT_TRUE(first && *first);
  EXPECT_EQ((*first)->status, 200);
  EXPECT_EQ(post({{"scenario", kSmallScenario}, {"client", "b"}, {"seq", 2}})->status, 200);  // free again
}

TEST_F(ServeHttp, ANewerRequestOfTheSameClientSupersedesTheWaitingOneWith409) {
  start();
  std::optional<httplib::Result> first, second, third;
  std::thread t1([&] { first.emplace(post({{"scenario", kLong}, {"client", "p"}, {"seq", 1}})); });
  ASSERT_TRUE(eventually([&] { return status_field("running") == 1; }));
  std::thread t2([&] { second.emplace(post({{"scenario", kSmallScenario}, {"client", "p"}, {"seq", 2}})); });
  ASSERT_TRUE(eventually([&] { return status_field("waiting") == 1; }));
  std::thread t3([&] { third.emplace(post({{"scenario", kSmallScenario}, {"client", "p"}, {"seq", 3}})); });
  t2.join();
  ASSERT_TRUE(second);
  expect_json_error(*second, 409, "superseded by request 3 of the same client");
  EXPECT_EQ(json::parse((*second)->body)["superseded"], true);
  t1.join();
  t3.join();
  ASSERT_TRUE(first && *first);
  EXPECT_EQ((*first)->status, 200);
  ASSERT_TRUE(third && *third);
  EXPECT_EQ((*third)->status, 200);
  EXPECT_EQ(json::parse((*third)->body)["seq"], 3);
  // An answer to an older seq would be stale: refused.
  const auto stale = post({{"scenario", kSmallScenario}, {"client", "p"}, {"seq", 2}});
  expect_json_error(stale, 409, "seq 2 is not newer than 3");
  EXPECT_EQ(json::parse(stale->body)["superseded"], false);
}

TEST_F(ServeHttp, StopWaitsForTheRunningRequestAndReleasesTheWaitingOne) {
  start();
  std::optional<httplib::Result> first, second;
  std::thread t1([&] { first.emplace(post({{"scenario", kLong}, {"client", "p"}, {"seq", 1}})); });
  ASSERT_TRUE(eventually([&] { return status_field("running") == 1; }));
  std::thread t2([&] { second.emplace(post({{"scenario", kSmallScenario}, {"client", "p"}, {"seq", 2}})); });
  ASSERT_TRUE(eventually([&] { return status_field("waiting") == 1; }));
  server_->stop();  // returns once both handlers are done
  t1.join();
  t2.join();
  ASSERT_TRUE(first && *first);
  EXPECT_EQ((*first)->status, 200);
  ASSERT_TRUE(second);
  expect_json_error(*second, 503, "busy: the server is stopping");
  EXPECT_FALSE(client().Get("/api/status"));  // nothing listens any more
}

TEST(ServeServer, OnlyALoopbackHostAndAValidPort) {
  ServerOptions o;
  o.host = "0.0.0.0";
  o.port = 0;
  Server s(o);
  EXPECT_THROW(s.start(), ServeError);
  ServerOptions taken;
  taken.port = 0;
  Server a(taken);
  a.start();
  ServerOptions same;
  same.port = a.port();
  Server b(same);
  try {
    b.start();
    FAIL() << "two servers on one port";
  } catch (const ServeError& e) {
    EXPECT_NE(std::string(e.what()).find("`--port 0` picks a free port"), std::string::npos) << e.what();
  }
}

TEST_F(ServeHttp, APreviewALookaheadAndABinaryAnswerOverHttp) {
  start();
  const json base{{"scenario", kSmallScenario}, {"source", "small.toml"}, {"client", "b"}, {"points", 100}};
  const auto with = [&](json extra) {
    json b = base;
    b.update(extra);
    return b;
  };
  // The preview: labelled, no metrics; its own seq lane.
  const auto p = post(with({{"seq", 1}, {"preview", true}, {"overrides", {"controller.smc.c=4"}}}));
  ASSERT_TRUE(p);
  ASSERT_EQ(p->status, 200) << p->body;
  const json pj = json::parse(p->body);
  EXPECT_EQ(pj["preview"], true);
  EXPECT_FALSE(pj["controllers"][0].contains("metrics"));
  EXPECT_FALSE(pj.contains("best"));
  // The exact run of the same input follows with the same seq (another lane), filling the metrics.
  const auto e = post(with({{"seq", 1}, {"overrides", {"controller.smc.c=4"}}}));
  ASSERT_TRUE(e);
  ASSERT_EQ(e->status, 200) << e->body;
  const json ej = json::parse(e->body);
  EXPECT_FALSE(ej.contains("preview"));
  EXPECT_TRUE(ej["controllers"][1]["metrics"].contains("iae_rad_s"));
  EXPECT_EQ(ej["reused"], json::array());
  // A look-ahead of the next step: only the SMC runs; a revisit of it simulates nothing.
  const auto a = post(with({{"seq", 1}, {"lookahead", true}, {"overrides", {"controller.smc.c=4.5"}}}));
  ASSERT_TRUE(a);
  ASSERT_EQ(a->status, 200) << a->body;
  const json aj = json::parse(a->body);
  EXPECT_EQ(aj["lookahead"], true);
  EXPECT_EQ(aj["simulated"], json({"smc"}));
  EXPECT_EQ(aj["reused"], json({"i-nftsmc"}));
  EXPECT_FALSE(aj.contains("controllers"));
  // The revisit, asked for in binary by its Accept header.
  httplib::Headers accept{{"Accept", "application/octet-stream"}};
  const auto r = client().Post("/api/simulate", accept, with({{"seq", 2}, {"overrides", {"controller.smc.c=4.5"}}}).dump(),
                               "application/json");
  ASSERT_TRUE(r);
  ASSERT_EQ(r->status, 200) << r->body;
  EXPECT_EQ(r->get_header_value("Content-Type"), "application/octet-stream");
  ASSERT_GE(r->body.size(), 12u);
  EXPECT_EQ(r->body.substr(0, 4), "EOSB");
  const std::size_t h = static_cast<unsigned char>(r->body[8]) | static_cast<unsigned char>(r->body[9]) << 8 |
                        static_cast<unsigned char>(r->body[10]) << 16 | static_cast<unsigned char>(r->body[11]) << 24;
  const json rj = json::parse(r->body.substr(12, h));
  EXPECT_EQ(rj["reused"], json({"i-nftsmc", "smc"}));  // from the look-ahead store: no simulation
  EXPECT_EQ(rj["binary"]["dtype"], "float32");
  EXPECT_EQ(r->body.size(), 12 + h + 14u * 200u * 4u);  // 14 arrays: t_s, reference_rad, 6 per controller
  const ScenarioRun lib = run_scenario(load_scenario_string(kSmallScenario, "small.toml", {"controller.smc.c=4.5"}), 1);
  EXPECT_EQ(rj["controllers"][1]["metrics"], metrics_json(lib.runs[1]));
  // "format" in the body wins over Accept; a bad one is a 400.
  const auto f = client().Post("/api/simulate", accept,
                               with({{"seq", 3}, {"format", "json"}, {"overrides", {"controller.smc.c=4.5"}}}).dump(),
                               "application/json");
  ASSERT_TRUE(f);
  EXPECT_EQ(f->get_header_value("Content-Type"), "application/json");
  expect_json_error(post(with({{"seq", 4}, {"format", "xml"}})), 400, "request body: format: expected");
  expect_json_error(post(with({{"seq", 5}, {"preview", true}, {"lookahead", true}})), 400,
                    "request body: preview and lookahead");
}

}  // namespace
