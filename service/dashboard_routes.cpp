#include "service/dashboard_routes.hpp"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <chrono>
#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string_view>

#include <nlohmann/json.hpp>

#include "service/dashboard_api.hpp"
#include "service/dashboard_pages.hpp"
#include "service/job_store.hpp"
#include "tuner/jobs/job.hpp"
#include "tuner/jobs/job_error.hpp"

namespace quadtune {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

HttpResponse json_response(int status, const json& body) {
  HttpResponse r;
  r.status = status;
  r.content_type = "application/json";
  r.body = body.dump();
  r.headers.emplace_back("Cache-Control", "no-store");
  return r;
}

HttpResponse error_response(int status, const std::string& message) {
  return json_response(status, json{{"error", message}});
}

HttpResponse page_response(std::string_view html) {
  HttpResponse r;
  r.content_type = "text/html; charset=utf-8";
  r.body = std::string(html);
  // Only our own script and style: the pages load nothing from anywhere else.
  r.headers.emplace_back("Content-Security-Policy",
                         "default-src 'none'; script-src 'self'; style-src 'self'; "
                         "img-src 'self' data:; connect-src 'self'; base-uri 'none'; "
                         "form-action 'none'; frame-ancestors 'none'");
  return r;
}

HttpResponse asset_response(std::string_view body, const char* type) {
  HttpResponse r;
  r.content_type = type;
  r.body = std::string(body);
  r.headers.emplace_back("Cache-Control", "no-cache");
  return r;
}

// A path that no route could mean: "..", "//", a backslash, anything but [A-Za-z0-9/._-].
bool is_plain_path(std::string_view path) {
  if (path.empty() || path.front() != '/') return false;
  if (path.find("..") != std::string_view::npos || path.find("//") != std::string_view::npos) {
    return false;
  }
  return std::all_of(path.begin(), path.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '/' || c == '.' || c == '_' ||
           c == '-';
  });
}

// "/a/b/c" -> {"a", "b", "c"} ("/" -> {}).
std::vector<std::string_view> segments_of(std::string_view path) {
  std::vector<std::string_view> out;
  std::size_t b = 1;
  while (b <= path.size()) {
    const std::size_t e = std::min(path.find('/', b), path.size());
    if (e > b) out.push_back(path.substr(b, e - b));
    b = e + 1;
  }
  return out;
}

// A positive id of at most 18 digits (no sign, no leading zero), as the store gives out.
std::optional<std::int64_t> parse_id(std::string_view s) {
  if (s.empty() || s.size() > 18 || s.front() == '0') return std::nullopt;
  std::int64_t v = 0;
  const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
  if (r.ec != std::errc() || r.ptr != s.data() + s.size() || v <= 0) return std::nullopt;
  return v;
}

// An integer query parameter in [lo, hi]; throws std::invalid_argument with the sentence.
long int_param(const HttpRequest& req, const std::string& name, long fallback, long lo, long hi) {
  const auto it = req.params.find(name);
  if (it == req.params.end()) return fallback;
  long v = 0;
  const std::string& s = it->second;
  const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
  if (s.empty() || r.ec != std::errc() || r.ptr != s.data() + s.size() || v < lo || v > hi) {
    throw std::invalid_argument(name + " = " + s + ": expected an integer from " +
                                std::to_string(lo) + " to " + std::to_string(hi));
  }
  return v;
}

std::string header_of(const HttpRequest& req, const std::string& name) {
  const auto it = req.headers.find(name);
  return it == req.headers.end() ? std::string() : it->second;
}

// Compares without stopping at the first difference, so the time taken does not tell an
// attacker how much of a guessed token was right.
bool same_secret(std::string_view a, std::string_view b) {
  unsigned char diff = a.size() == b.size() ? 0 : 1;
  for (std::size_t i = 0; i < a.size(); ++i) {
    diff |= static_cast<unsigned char>(a[i] ^ (i < b.size() ? b[i] : 0));
  }
  return diff == 0;
}

// "localhost:8321" -> "localhost"; "[::1]:8321" -> "::1".
std::string host_name_of(std::string host) {
  std::transform(host.begin(), host.end(), host.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (!host.empty() && host.front() == '[') {
    const auto close = host.find(']');
    return close == std::string::npos ? host : host.substr(1, close - 1);
  }
  const auto colon = host.find(':');
  return colon == std::string::npos ? host : host.substr(0, colon);
}

}  // namespace

std::optional<std::string> DashboardOptions::validate() const {
  auto num = [](double v) {
    std::ostringstream s;
    s << v;
    return s.str();
  };
  if (store_file.empty()) return std::string("dashboard.store_file is empty");
  if (!(rate_per_s >= 0.0) || !std::isfinite(rate_per_s)) {
    return "dashboard.rate_per_s = " + num(rate_per_s) + ": must be finite and >= 0";
  }
  if (!(rate_burst >= 1.0) || !std::isfinite(rate_burst)) {
    return "dashboard.rate_burst = " + num(rate_burst) + ": must be finite and at least 1";
  }
  if (max_body_bytes == 0) return std::string("dashboard.max_body_bytes = 0: must be at least 1");
  return std::nullopt;
}

Dashboard::Dashboard(DashboardOptions options) : options_(std::move(options)) {
  if (auto problem = options_.validate()) throw std::invalid_argument(*problem);
}

double Dashboard::now() const {
  if (options_.clock) return options_.clock();
  using namespace std::chrono;
  return duration<double>(system_clock::now().time_since_epoch()).count();
}

// A token bucket per address: rate_burst requests at once, refilled at rate_per_s.
bool Dashboard::admit(const std::string& address) {
  if (options_.rate_per_s <= 0.0) return true;
  const double t = now();
  std::lock_guard lock(rate_mutex_);
  if (buckets_.size() > 4096) {  // forget addresses that have been quiet long enough to be full
    std::erase_if(buckets_, [&](const auto& kv) {
      return t - kv.second.updated_at > options_.rate_burst / options_.rate_per_s;
    });
  }
  auto [it, fresh] = buckets_.try_emplace(address, Bucket{options_.rate_burst, t});
  Bucket& b = it->second;
  if (!fresh) {
    b.tokens = std::min(options_.rate_burst, b.tokens + (t - b.updated_at) * options_.rate_per_s);
    b.updated_at = t;
  }
  if (b.tokens < 1.0) return false;
  b.tokens -= 1.0;
  return true;
}

HttpResponse Dashboard::handle(const HttpRequest& req) {
  if (!admit(req.remote_addr)) {
    HttpResponse r = error_response(429, "too many requests from " + req.remote_addr +
                                             "; slow down (the limit is " +
                                             std::to_string(static_cast<long>(options_.rate_per_s)) +
                                             " per second)");
    r.headers.emplace_back("Retry-After", "1");
    return r;
  }
  if (!options_.allowed_hosts.empty()) {
    const std::string host = host_name_of(header_of(req, "host"));
    const auto& allowed = options_.allowed_hosts;
    if (std::find(allowed.begin(), allowed.end(), host) == allowed.end()) {
      return error_response(403, "Host '" + header_of(req, "host") +
                                     "' is not this dashboard's (it serves localhost only)");
    }
  }
  if (!is_plain_path(req.path)) return error_response(404, "no such page");
  if (req.body.size() > options_.max_body_bytes) {
    return error_response(413, "request body of " + std::to_string(req.body.size()) +
                                   " bytes is larger than the limit of " +
                                   std::to_string(options_.max_body_bytes));
  }
  try {
    return route(req);
  } catch (const std::invalid_argument& e) {
    return error_response(400, e.what());
  } catch (const JobStoreLocked& e) {
    HttpResponse r = error_response(503, e.what());
    r.headers.emplace_back("Retry-After", "2");
    return r;
  } catch (const std::exception& e) {
    return error_response(500, e.what());
  }
}

HttpResponse Dashboard::route(const HttpRequest& req) {
  if (req.method == "GET" || req.method == "HEAD") return get(req);
  if (req.method == "POST") return post(req);
  HttpResponse r = error_response(405, "method " + req.method + " is not allowed here");
  r.headers.emplace_back("Allow", "GET, HEAD, POST");
  return r;
}

HttpResponse Dashboard::get(const HttpRequest& req) {
  const auto seg = segments_of(req.path);
  const std::size_t n = seg.size();
  const double t = now();
  std::error_code ec;
  const bool have_store = fs::exists(options_.store_file, ec);
  auto reader = [&] { return JobStore::open_read_only(options_.store_file); };

  if (n == 0) return page_response(queue_page_html());
  if (n == 2 && seg[0] == "static" && seg[1] == "dashboard.js") {
    return asset_response(dashboard_js(), "text/javascript; charset=utf-8");
  }
  if (n == 2 && seg[0] == "static" && seg[1] == "dashboard.css") {
    return asset_response(dashboard_css(), "text/css; charset=utf-8");
  }
  if (seg[0] == "jobs" && n >= 2) {
    const auto id = parse_id(seg[1]);
    if (!id) return error_response(404, "no such page");
    if (n == 2) return page_response(job_page_html());
    std::string what(seg[2]);
    if (n == 4 && seg[2] == "export") what += "/" + std::string(seg[3]);
    if (n > 4 || (n == 4 && seg[2] != "export")) return error_response(404, "no such page");
    if (!have_store) return error_response(404, "no job " + std::to_string(*id));
    auto store = reader();
    const auto job = store.get(*id);
    if (!job) return error_response(404, "no job " + std::to_string(*id));
    auto d = job_download(*job, what);
    if (!d) return error_response(404, "job " + std::to_string(*id) + " has no " + what + " (yet)");
    if (!d->refused.empty()) return error_response(409, d->refused);
    HttpResponse r;
    r.content_type = d->content_type;
    r.body = std::move(d->body);
    r.headers.emplace_back("Content-Disposition", "attachment; filename=\"" + d->filename + "\"");
    return r;
  }
  if (seg[0] == "reports" && n == 2) {
    const auto id = parse_id(seg[1]);
    if (!id || !have_store) return error_response(404, "no such report");
    auto store = reader();
    const auto report = store.get_report(*id);
    if (!report) return error_response(404, "no report " + std::to_string(*id));
    std::ifstream in(report->path, std::ios::binary);
    if (!in) {
      return error_response(404, "report " + std::to_string(*id) + ": " + report->path +
                                     " is gone (moved or deleted)");
    }
    std::stringstream ss;
    ss << in.rdbuf();
    HttpResponse r;
    r.content_type = "text/html; charset=utf-8";
    r.body = ss.str();
    // The study report is self-contained (inline SVG and style); it may load nothing.
    r.headers.emplace_back("Content-Security-Policy",
                           "default-src 'none'; style-src 'unsafe-inline'; img-src data:; "
                           "frame-ancestors 'none'");
    return r;
  }
  if (seg[0] != "api") return error_response(404, "no such page");

  if (n == 2 && seg[1] == "info") {
    json info = {{"writable", writable()},
                 {"store", options_.store_file.string()},
                 {"store_exists", have_store},
                 {"max_body_bytes", options_.max_body_bytes}};
    if (options_.server_load) {
      const ServerLoad l = options_.server_load();
      info["server"] = {{"threads", l.threads},   {"queue_capacity", l.queue_capacity},
                        {"pending", l.pending},   {"busy", l.busy},
                        {"accepted", l.accepted}, {"refused", l.refused},
                        {"timed_out", l.timed_out}};
    }
    return json_response(200, info);
  }
  if (n == 2 && seg[1] == "reports") {
    json a = json::array();
    if (have_store) {
      auto store = reader();
      for (const ReportRecord& r : store.list_reports()) {
        a.push_back({{"id", r.id}, {"title", r.title}, {"created_at", r.created_at},
                     {"href", "/reports/" + std::to_string(r.id)}});
      }
    }
    return json_response(200, a);
  }
  if (n < 2 || seg[1] != "jobs") return error_response(404, "no such API");
  if (n == 2) {
    JobQuery q;
    q.offset = int_param(req, "offset", 0, 0, 1'000'000'000);
    q.limit = int_param(req, "limit", 50, 1, 1000);
    if (const auto it = req.params.find("status"); it != req.params.end() && !it->second.empty()) {
      q.status = parse_job_status(it->second);
      if (!q.status) {
        throw std::invalid_argument("status = " + it->second +
                                    ": expected queued, running, done, failed or cancelled");
      }
    }
    if (!have_store) {
      json o = {{"total", 0}, {"offset", q.offset}, {"limit", q.limit}, {"jobs", json::array()}};
      o["counts"] = {{"queued", 0}, {"running", 0}, {"done", 0}, {"failed", 0}, {"cancelled", 0}};
      o["note"] = "no job store at " + options_.store_file.string() + " yet";
      return json_response(200, o);
    }
    auto store = reader();
    return json_response(200, jobs_json(store, q, t));
  }
  const auto id = parse_id(seg[2]);
  if (!id || n > 4) return error_response(404, "no such API");
  if (!have_store) return error_response(404, "no job " + std::to_string(*id));
  auto store = reader();
  if (n == 3) {
    auto detail = job_detail_json(store, *id, t);
    if (!detail) return error_response(404, "no job " + std::to_string(*id));
    return json_response(200, *detail);
  }
  if (seg[3] == "history") {
    const auto job = store.get(*id);
    if (!job) return error_response(404, "no job " + std::to_string(*id));
    const long points = int_param(req, "points", static_cast<long>(kHistoryDefaultPoints), 2,
                                  static_cast<long>(kHistoryMaxPoints));
    return json_response(200, history_json(job->result_dir, static_cast<std::size_t>(points)));
  }
  return error_response(404, "no such API");
}

HttpResponse Dashboard::post(const HttpRequest& req) {
  const auto seg = segments_of(req.path);
  const bool submit = seg.size() == 2 && seg[0] == "api" && seg[1] == "jobs";
  const bool cancel = seg.size() == 4 && seg[0] == "api" && seg[1] == "jobs" &&
                      seg[3] == "cancel" && parse_id(seg[2]);
  if (!submit && !cancel) return error_response(404, "no such API");
  if (!writable()) {
    return error_response(403, "this dashboard is read-only: start quadtune serve with --token "
                               "to allow submit and cancel");
  }
  const std::string auth = header_of(req, "authorization");
  constexpr std::string_view kBearer = "Bearer ";
  if (auth.size() <= kBearer.size() || auth.compare(0, kBearer.size(), kBearer) != 0 ||
      !same_secret(std::string_view(auth).substr(kBearer.size()), options_.token)) {
    return error_response(403, "missing or wrong token (send Authorization: Bearer <token>)");
  }

  if (submit) {
    // Exactly the check `quadtune submit` makes (the job parser, its message), so that a job
    // that is queued can run; nothing is queued when it fails.
    const long priority = int_param(req, "priority", 0, -1'000'000, 1'000'000);
    JobSpec spec;
    try {
      spec = parse_job_text(req.body, "POST /api/jobs", options_.submit_base_dir);
    } catch (const JobError& e) {
      return error_response(400, e.what());
    }
    std::string name = spec.name;
    if (const auto it = req.params.find("name"); it != req.params.end()) {
      if (it->second.empty()) throw std::invalid_argument("name is empty");
      name = it->second;
    }
    auto store = JobStore::open(options_.store_file, true);
    const std::string base = options_.submit_base_dir.string();
    const auto id = store.submit(name, req.body, static_cast<int>(priority), JobSource{"", base});
    json o = {{"id", id}, {"name", name}, {"priority", priority},
              {"message", "job " + std::to_string(id) + " '" + name + "' queued (priority " +
                              std::to_string(priority) + ")"}};
    return json_response(201, o);
  }

  const std::int64_t id = *parse_id(seg[2]);
  std::error_code ec;
  if (!fs::exists(options_.store_file, ec)) return error_response(404, "no job " + std::to_string(id));
  auto store = JobStore::open(options_.store_file, false);
  const CancelResult r = store.request_cancel(id);
  json o = {{"message", r.message},
            {"status", r.status ? json(std::string(job_status_name(*r.status))) : json()}};
  switch (r.outcome) {
    case CancelOutcome::Cancelled:
    case CancelOutcome::StopRequested: return json_response(200, o);
    case CancelOutcome::AlreadyFinished:
      o["error"] = r.message + "; nothing to cancel";
      return json_response(409, o);
    case CancelOutcome::NoSuchJob: break;
  }
  return error_response(404, "no job " + std::to_string(id));
}

}  // namespace quadtune
