// hddcal steer JOB.json [--port 8080] [--bind 127.0.0.1] [--token T] [--max-clients 32]
//              [--bit-offset M] [--rod-length M] [--rejoin M] [--poll S]
// The driller's screen over a job folder that grows (docs/steer.md): the job taken in as it
// changes (LiveJob), its state served read-only over HTTP (cpp-httplib) to a page that follows it
// by server-sent events. Binds the loopback unless told otherwise; beyond it a token is
// required. Serves only its page, the state and the job's outputs; any other method or path is
// refused. A bounded number of clients, each sent only the newest state (no queue to grow).
#include <fmt/format.h>

#include <Eigen/Dense>  // before httplib.h: the system's network headers it pulls in break Eigen's under clang
#include <chrono>
#include <condition_variable>
#include <map>
#include <mutex>
#include <thread>

#include "commands.hpp"
#include "format.hpp"
#include "hddcal/core/errors.hpp"
#include "hddcal/job/live_job.hpp"
#include "hddcal/output/job_report.hpp"
#include "hddcal/output/steer_page.hpp"

#include <httplib.h>

namespace hddcal::cli {

namespace {

struct SteerArgs {
  std::string job, bind = "127.0.0.1", token;
  int port = 8080;
  int max_clients = 32;
  double poll_s = 0.25;
  LiveJobOptions live;
};

bool loopback(const std::string& host) { return host == "127.0.0.1" || host == "::1" || host == "localhost"; }

/// What the server serves: the newest state and the job's outputs, under one lock; a condition
/// the event streams wait on.
struct Published {
  std::mutex m;
  std::condition_variable changed;
  std::uint64_t version = 0;
  std::string state = "{}";
  std::map<std::string, std::string> files;  ///< the job's outputs by name (path.csv, …)
  int clients = 0;
  bool stopping = false;
};

void publish(const LiveJob& live, Published& p) {
  std::map<std::string, std::string> files;
  bool have_files = false;
  if (live.result()) {
    try {
      for (auto& [name, text] : job_files(*live.result(), false, "")) files[name] = std::move(text);
      have_files = true;
    } catch (const std::exception& e) {
      fmt::print(stderr, "hddcal steer: the job's outputs not made: {}\n", e.what());
    }
  }
  std::string state = steer_state_json(live);
  {
    const std::lock_guard<std::mutex> lock(p.m);
    p.version = live.version();
    p.state = std::move(state);
    if (have_files) p.files = std::move(files);
  }
  p.changed.notify_all();
}

/// The refresh loop: the job taken in every poll, published when it moved on; a line each.
void watch(LiveJob& live, Published& p, double poll_s, httplib::Server& server) {
  while (!interrupted()) {
    try {
      if (live.refresh()) {
        publish(live, p);
        if (!live.error().empty()) fmt::print(stderr, "hddcal steer: input not taken: {}\n", live.error());
        else
          fmt::print("state {}: {} stations to md {:.2f} m ({:.0f} ms)\n", live.version(), live.result()->stations.size(),
                     live.picture()->md_m, live.compute_s() * 1e3);
        std::fflush(stdout);
      }
    } catch (const Interrupted&) {
      break;
    }
    std::this_thread::sleep_for(std::chrono::duration<double>(poll_s));
  }
  {
    const std::lock_guard<std::mutex> lock(p.m);
    p.stopping = true;
  }
  p.changed.notify_all();
  server.stop();
}

/// The token where one is asked: `?token=` or `Authorization: Bearer`.
bool authorised(const httplib::Request& req, const std::string& token) {
  if (token.empty()) return true;
  if (req.has_param("token") && req.get_param_value("token") == token) return true;
  return req.get_header_value("Authorization") == "Bearer " + token;
}

void routes(httplib::Server& s, Published& p, const SteerArgs& a, const std::string& title) {
  const std::string page = steer_page_html(title);
  const auto guard = [&a](const httplib::Request& req, httplib::Response& res) {
    if (authorised(req, a.token)) return true;
    res.status = 401;
    res.set_content("a token is needed\n", "text/plain");
    return false;
  };
  s.Get("/", [&, page, guard](const httplib::Request& req, httplib::Response& res) {
    if (guard(req, res)) res.set_content(page, "text/html; charset=utf-8");
  });
  s.Get("/state", [&, guard](const httplib::Request& req, httplib::Response& res) {
    if (!guard(req, res)) return;
    const std::lock_guard<std::mutex> lock(p.m);
    res.set_content(p.state, "application/json");
  });
  s.Get(R"(/files/([A-Za-z0-9._-]+))", [&, guard](const httplib::Request& req, httplib::Response& res) {
    if (!guard(req, res)) return;
    const std::lock_guard<std::mutex> lock(p.m);
    const auto it = p.files.find(req.matches[1]);
    if (it == p.files.end()) {
      res.status = 404;
      return;
    }
    res.set_content(it->second, "text/plain; charset=utf-8");
  });
  s.Get("/events", [&, guard](const httplib::Request& req, httplib::Response& res) {
    if (!guard(req, res)) return;
    {
      const std::lock_guard<std::mutex> lock(p.m);
      if (p.clients >= a.max_clients) {
        res.status = 503;
        res.set_content("too many clients\n", "text/plain");
        return;
      }
      ++p.clients;
    }
    auto sent = std::make_shared<std::uint64_t>(~std::uint64_t{0});
    res.set_header("Cache-Control", "no-store");
    res.set_chunked_content_provider(
        "text/event-stream",
        [&p, sent](std::size_t, httplib::DataSink& sink) {
          std::unique_lock<std::mutex> lock(p.m);
          // Each client is sent the newest state only: nothing queues behind a slow one.
          p.changed.wait_for(lock, std::chrono::seconds(15), [&] { return p.stopping || p.version != *sent; });
          if (p.stopping) return false;
          std::string msg = p.version != *sent ? "data: " + p.state.substr(0, p.state.size() - 1) + "\n\n" : ": keep-alive\n\n";
          *sent = p.version;
          lock.unlock();
          return sink.write(msg.data(), msg.size());
        },
        [&p](bool) {
          const std::lock_guard<std::mutex> lock(p.m);
          --p.clients;
        });
  });
  // Read-only: every other method refused.
  const auto refuse = [](const httplib::Request&, httplib::Response& res) {
    res.status = 405;
    res.set_content("read-only\n", "text/plain");
  };
  s.Post(".*", refuse);
  s.Put(".*", refuse);
  s.Delete(".*", refuse);
  s.Patch(".*", refuse);
}

int run_steer(SteerArgs& a) {
  if (!loopback(a.bind) && a.token.empty())
    throw ArgumentError(fmt::format("--bind {}: beyond the loopback a --token is required", a.bind));
  if (a.max_clients < 1 || a.max_clients > 1000) throw ArgumentError("--max-clients lies in 1…1000");
  if (!(a.poll_s >= 0.02 && a.poll_s <= 60)) throw ArgumentError("--poll lies in 0.02…60 s");
  a.live.job.read.stop = interrupt_flag();
  a.live.job.fusion.stop = interrupt_flag();
  LiveJob live(a.job, a.live);
  Published p;
  httplib::Server server;
  const int pool = a.max_clients + 4;
  server.new_task_queue = [pool] { return new httplib::ThreadPool(static_cast<std::size_t>(pool)); };
  server.set_payload_max_length(1 << 16);
  server.set_keep_alive_max_count(100);
  // Short waits on idle connections: a stop (Ctrl-C, SIGTERM) ends the server within a second.
  server.set_keep_alive_timeout(1);
  server.set_read_timeout(1);
  routes(server, p, a, std::filesystem::path(a.job).parent_path().filename().string());
  if (!server.bind_to_port(a.bind, a.port))
    throw ArgumentError(fmt::format("--bind {} --port {}: cannot listen there (in use?)", a.bind, a.port));
  fmt::print("steer: http://{}:{}/ over {} (Ctrl-C stops)\n", a.bind, a.port, a.job);
  std::fflush(stdout);
  std::thread watcher([&] { watch(live, p, a.poll_s, server); });
  server.listen_after_bind();
  watcher.join();
  return interrupted() ? interrupt_exit_status() : kExitOk;
}

}  // namespace

Action add_steer(CLI::App& app) {
  auto a = std::make_shared<SteerArgs>();
  app.add_option("job", a->job, "JOB.json of the job being drilled (its folder grows)")->required();
  app.add_option("--port", a->port, "the port to serve on")->check(CLI::Range(1, 65535))->capture_default_str();
  app.add_option("--bind", a->bind, "the address to serve on (beyond the loopback --token is required)")->capture_default_str();
  app.add_option("--token", a->token, "a token every request must carry (?token= or Authorization: Bearer)");
  app.add_option("--max-clients", a->max_clients, "clients following the state at once")->capture_default_str();
  app.add_option("--bit-offset", a->live.bit_offset_m, "the bit ahead of the sensors along the hole (m)")->capture_default_str();
  app.add_option("--rod-length", a->live.rod_length_m, "one rod (m)")->capture_default_str();
  app.add_option("--rejoin", a->live.rejoin_m, "the steer back rejoins the plan this far ahead of the bit (m)")->capture_default_str();
  app.add_option("--poll", a->poll_s, "how often the job's files are looked at (s)")->capture_default_str();
  return [a]() { return run_steer(*a); };
}

}  // namespace hddcal::cli
