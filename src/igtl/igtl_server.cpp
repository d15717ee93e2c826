#include "cathnav/igtl/igtl_server.hpp"

#include <array>
#include <chrono>
#include <cstdio>
#include <deque>
#include <list>
#include <stdexcept>

// GCC 12 warns (-Wtsan) that ThreadSanitizer does not model the std::atomic_thread_fence in
// Asio's handler invocation. The io_context runs on the server thread only; the one handler
// handed over from another thread (stop()'s post) goes through the scheduler's mutex, which
// TSan does see, so the fence carries nothing it would need.
#if defined(__GNUC__) && !defined(__clang__) && __GNUC__ >= 12
#pragma GCC diagnostic ignored "-Wtsan"
#endif
#include <boost/asio.hpp>

#include "cathnav/app/navigation_stack.hpp"
#include "cathnav/igtl/message_handler.hpp"
#include "cathnav/igtl/stream_messages.hpp"

namespace cathnav::igtl {

namespace asio = boost::asio;
using asio::ip::tcp;

IgtlServerOptions IgtlServerOptions::fromConfig(const config::IgtlConfig& cfg) {
  IgtlServerOptions o;
  o.bind_address = cfg.bind_address;
  o.port = cfg.port;
  o.accept_targets = cfg.accept_targets;
  return o;
}

struct IgtlServer::Impl {
  struct Session {
    explicit Session(asio::io_context& io) : socket(io) {}
    tcp::socket socket;
    std::string peer;
    InboundMessageHandler handler;
    std::array<std::uint8_t, 8192> rx{};
    std::deque<std::shared_ptr<const Bytes>> tx;
    std::size_t tx_bytes = 0;
    bool writing = false;
    bool open = true;
    int ignores_logged = 0;
    bool drop_logged = false;
  };
  using SessionPtr = std::shared_ptr<Session>;

  Impl(IgtlServer& owner, const app::LatestValueBuffer<app::PoseFrame>& frames,
       const app::LatestValueBuffer<app::ControlStatus>& status, model::CalibrationVectors calibration, RequestSink submit,
       app::FaultLog& log, const Clock& clock, IgtlServerOptions options)
      : owner(owner), frames(frames), status(status), calibration(calibration), submit(std::move(submit)), log(log),
        clock(clock), options(std::move(options)), acceptor(io), timer(io) {}

  IgtlServer& owner;
  const app::LatestValueBuffer<app::PoseFrame>& frames;
  const app::LatestValueBuffer<app::ControlStatus>& status;
  model::CalibrationVectors calibration;
  RequestSink submit;
  app::FaultLog& log;
  const Clock& clock;
  IgtlServerOptions options;
  double unix_minus_clock_s = 0.0;

  asio::io_context io;
  tcp::acceptor acceptor;
  asio::steady_timer timer;
  std::list<SessionPtr> sessions;
  bool stopping = false;

  // Poll state (server thread only).
  std::uint64_t seen_frame_seq = 0;
  std::uint64_t seen_status_seq = 0;
  std::optional<NavigatorStatusText> last_status;
  std::shared_ptr<const Bytes> last_status_message;
  std::optional<NetworkTarget> pending_target;
  std::string pending_from;
  std::optional<NetworkTarget> last_submitted;
  struct ControlGate {
    app::SafetyState safety;
    control::NavMode mode;
  };
  std::optional<ControlGate> control_known;
  double last_submit_s = -1e300;

  struct AtomicCounters {
    std::atomic<std::uint64_t> clients_accepted{0}, clients_open{0}, frames_streamed{0}, status_messages{0},
        messages_ignored{0}, connections_closed_unsound{0}, targets_submitted{0}, messages_dropped_slow_client{0};
  } counters;

  void note(app::EventSeverity sev, app::EventCode code, const std::string& msg) {
    log.append(clock.now_s(), sev, app::EventSource::Network, code, "OpenIGTLink: " + msg);
  }

  // ---- connections ---------------------------------------------------------------------------
  void accept() {
    auto s = std::make_shared<Session>(io);
    acceptor.async_accept(s->socket, [this, s](const boost::system::error_code& ec) {
      if (stopping || ec == asio::error::operation_aborted) return;
      if (!ec) onAccepted(s);
      accept();
    });
  }

  void onAccepted(const SessionPtr& s) {
    boost::system::error_code ec;
    const auto remote = s->socket.remote_endpoint(ec);
    s->peer = ec ? std::string("?") : remote.address().to_string() + ":" + std::to_string(remote.port());
    if (sessions.size() >= options.max_clients) {
      note(app::EventSeverity::Warning, app::EventCode::NetworkConnection,
           "client " + s->peer + " refused: already " + std::to_string(sessions.size()) + " clients");
      s->socket.close(ec);
      return;
    }
    s->socket.set_option(tcp::no_delay(true), ec);
    sessions.push_back(s);
    note(app::EventSeverity::Info, app::EventCode::NetworkConnection, "client " + s->peer + " connected");
    ++counters.clients_accepted;
    counters.clients_open = sessions.size();
    if (last_status_message) send(s, last_status_message);  // a new client learns the state at once
    read(s);
  }

  void read(const SessionPtr& s) {
    s->socket.async_read_some(asio::buffer(s->rx), [this, s](const boost::system::error_code& ec, std::size_t n) {
      if (!s->open) return;
      if (ec) {
        close(s, ec == asio::error::eof ? std::string("disconnected") : "disconnected (" + ec.message() + ")",
              app::EventSeverity::Info);
        return;
      }
      for (const InboundDecision& d : s->handler.feed(s->rx.data(), n, owner.acceptTargets())) apply(s, d);
      if (s->handler.closed()) {
        close(s, "closed by the server", app::EventSeverity::Warning);
        return;
      }
      read(s);
    });
  }

  void apply(const SessionPtr& s, const InboundDecision& d) {
    switch (d.kind) {
      case InboundDecision::Kind::SubmitTarget:
        pending_target = d.target;
        pending_from = s->peer + " " + d.reason;
        submitPendingTarget();
        break;
      // Each event is logged before it is counted: whoever sees a counter move finds its line.
      case InboundDecision::Kind::Ignore:
        if (s->ignores_logged < options.max_logged_ignores_per_client) {
          ++s->ignores_logged;
          std::string what = d.type + (d.device.empty() ? "" : " '" + d.device + "'");
          note(app::EventSeverity::Warning, app::EventCode::NetworkMessageIgnored,
               "ignored " + what + " from " + s->peer + ": " + d.reason +
                   (s->ignores_logged == options.max_logged_ignores_per_client ? " (further ignored messages from this client are only counted)" : ""));
        }
        ++counters.messages_ignored;
        break;
      case InboundDecision::Kind::Close:
        note(app::EventSeverity::Warning, app::EventCode::NetworkMessageIgnored, "client " + s->peer + ": " + d.reason);
        ++counters.connections_closed_unsound;
        break;
    }
  }

  void close(const SessionPtr& s, const std::string& why, app::EventSeverity sev) {
    if (!s->open) return;
    s->open = false;
    boost::system::error_code ec;
    s->socket.shutdown(tcp::socket::shutdown_both, ec);
    s->socket.close(ec);
    sessions.remove(s);
    if (!stopping) note(sev, app::EventCode::NetworkConnection, "client " + s->peer + " " + why);
    counters.clients_open = sessions.size();
  }

  void send(const SessionPtr& s, const std::shared_ptr<const Bytes>& message) {
    if (!s->open) return;
    if (s->tx_bytes + message->size() > options.max_pending_bytes_per_client) {
      if (!s->drop_logged) {
        s->drop_logged = true;
        note(app::EventSeverity::Warning, app::EventCode::NetworkConnection,
             "client " + s->peer + " reads too slowly: messages for it are dropped");
      }
      ++counters.messages_dropped_slow_client;
      return;
    }
    s->tx.push_back(message);
    s->tx_bytes += message->size();
    if (!s->writing) writeNext(s);
  }

  void writeNext(const SessionPtr& s) {
    if (s->tx.empty() || !s->open) {
      s->writing = false;
      return;
    }
    s->writing = true;
    auto message = s->tx.front();
    asio::async_write(s->socket, asio::buffer(*message), [this, s, message](const boost::system::error_code& ec, std::size_t) {
      if (!s->open) return;
      s->tx.pop_front();
      s->tx_bytes -= message->size();
      if (ec) {
        close(s, "connection lost while sending (" + ec.message() + ")", app::EventSeverity::Info);
        return;
      }
      writeNext(s);
    });
  }

  void broadcast(const std::shared_ptr<const Bytes>& message) {
    // close() edits the list: iterate over a copy.
    const auto current = sessions;
    for (const auto& s : current) send(s, message);
  }

  // ---- streaming -----------------------------------------------------------------------------
  void schedulePoll() {
    timer.expires_after(std::chrono::duration_cast<std::chrono::steady_clock::duration>(
        std::chrono::duration<double>(options.poll_period_s)));
    timer.async_wait([this](const boost::system::error_code& ec) {
      if (ec || stopping) return;
      poll();
      schedulePoll();
    });
  }

  void poll() {
    if (frames.sequence() != seen_frame_seq) {
      if (auto f = frames.tryLatest()) {  // busy at this instant: next tick
        seen_frame_seq = f->sequence;
        if (!sessions.empty()) {
          const double t = f->value.received_s + unix_minus_clock_s;
          for (const auto& x : streamedTransforms(f->value, calibration)) {
            broadcast(std::make_shared<const Bytes>(packTransform(x.name, x.T_tracker_frame, t)));
          }
          ++counters.frames_streamed;
        }
      }
    }
    if (status.sequence() != seen_status_seq) {
      if (auto st = status.tryLatest()) {
        seen_status_seq = st->sequence;
        control_known = ControlGate{st->value.safety, st->value.nav.mode};
        const NavigatorStatusText text = navigatorStatusText(st->value);
        if (!last_status || text.status != last_status->status || text.code != last_status->code ||
            text.subcode != last_status->subcode) {
          last_status = text;
          last_status_message =
              std::make_shared<const Bytes>(packStatus(kNavigatorStatusName, text, st->value.updated_s + unix_minus_clock_s));
          if (!sessions.empty()) {
            broadcast(last_status_message);
            ++counters.status_messages;
          }
        }
      }
    }
    submitPendingTarget();
  }

  void submitPendingTarget() {
    if (!pending_target) return;
    const double now = clock.now_s();
    if (now - last_submit_s < options.min_target_interval_s) return;  // the newest one goes later
    const NetworkTarget t = *pending_target;
    pending_target.reset();
    if (!owner.acceptTargets()) {
      note(app::EventSeverity::Warning, app::EventCode::NetworkMessageIgnored,
           "target from " + pending_from + " dropped: targets from network were disabled meanwhile");
      return;
    }
    // A new task ends an operator STOP or a quality stop in the control thread: a target from
    // the network must never be the thing that does that, nor switch the navigator's mode.
    if (auto st = status.tryLatest()) control_known = ControlGate{st->value.safety, st->value.nav.mode};
    std::string refusal;
    if (!control_known) {
      refusal = "the navigator's state is not known yet";
    } else if (control_known->safety != app::SafetyState::Normal && control_known->safety != app::SafetyState::Slowed) {
      refusal = std::string("motion is halted (safety ") + app::safetyStateName(control_known->safety) +
                "): a network target never ends a STOP, a pause or a fault";
    } else if (control_known->mode != control::NavMode::Automatic) {
      refusal = "the navigator is not in automatic mode (network targets only redirect automatic navigation)";
    }
    if (!refusal.empty()) {
      note(app::EventSeverity::Warning, app::EventCode::NetworkMessageIgnored, "target from " + pending_from + " ignored: " + refusal);
      ++counters.messages_ignored;
      return;
    }
    if (last_submitted && last_submitted->on_tissue == t.on_tissue &&
        (last_submitted->position_tracker_mm - t.position_tracker_mm).norm() < 1e-3) {
      return;  // clients resend unchanged nodes; the navigator already has this target
    }
    control::AutomaticGoal goal;
    goal.source = control::TargetSource::TypedPoint;
    goal.target_tracker_mm = t.position_tracker_mm;
    goal.on_tissue = t.on_tissue;
    // Logged before it is handed on, so the line is there when the navigator acts on it.
    const Eigen::Vector3d& p = t.position_tracker_mm;
    char xyz[96];
    std::snprintf(xyz, sizeof xyz, "(%.2f, %.2f, %.2f) mm", p.x(), p.y(), p.z());
    note(app::EventSeverity::Warning, app::EventCode::NetworkTargetAccepted,
         std::string("automatic-navigation target ") + xyz + (t.on_tissue ? " on tissue" : "") + " from " + pending_from);
    submit(app::NavRequest::automaticGoal(goal));
    last_submitted = t;
    last_submit_s = now;
    ++counters.targets_submitted;
  }

  void shutdownAll() {
    stopping = true;
    boost::system::error_code ec;
    acceptor.close(ec);
    timer.cancel();
    const auto current = sessions;
    for (const auto& s : current) close(s, "server stopped", app::EventSeverity::Info);
  }
};

IgtlServer::IgtlServer(const app::LatestValueBuffer<app::PoseFrame>& frames,
                       const app::LatestValueBuffer<app::ControlStatus>& status, model::CalibrationVectors calibration,
                       RequestSink submit, app::FaultLog& log, const Clock& clock, IgtlServerOptions options)
    : accept_targets_(options.accept_targets) {
  if (!submit) throw std::invalid_argument("IgtlServer: a request sink is required");
  impl_ = std::make_unique<Impl>(*this, frames, status, calibration, std::move(submit), log, clock, std::move(options));
}

IgtlServer::IgtlServer(app::NavigationStack& stack, model::CalibrationVectors calibration, const Clock& clock,
                       IgtlServerOptions options)
    : IgtlServer(stack.frames(), stack.controlStatus(), calibration, [&stack](const app::NavRequest& r) { stack.submit(r); },
                 stack.log(), clock, std::move(options)) {}

IgtlServer::~IgtlServer() { stop(); }

void IgtlServer::start() {
  if (running_ || stopped_) throw std::logic_error("IgtlServer: start() once");
  Impl& m = *impl_;
  boost::system::error_code ec;
  const auto address = asio::ip::make_address(m.options.bind_address, ec);
  if (ec) throw std::runtime_error("OpenIGTLink: '" + m.options.bind_address + "' is not an IP address");
  if (m.options.port < 0 || m.options.port > 65535) throw std::runtime_error("OpenIGTLink: port out of range");
  const tcp::endpoint endpoint(address, static_cast<unsigned short>(m.options.port));
  auto fail = [&](const char* step) {
    throw std::runtime_error(std::string("OpenIGTLink: cannot ") + step + " " + m.options.bind_address + ":" +
                             std::to_string(m.options.port) + " (" + ec.message() + ")");
  };
  m.acceptor.open(endpoint.protocol(), ec);
  if (ec) fail("open a socket for");
  m.acceptor.set_option(tcp::acceptor::reuse_address(true), ec);
  m.acceptor.bind(endpoint, ec);
  if (ec) fail("listen on");
  m.acceptor.listen(asio::socket_base::max_listen_connections, ec);
  if (ec) fail("listen on");
  port_ = m.acceptor.local_endpoint().port();
  m.unix_minus_clock_s =
      m.options.unix_minus_clock_s
          ? *m.options.unix_minus_clock_s
          : std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count() - m.clock.now_s();
  m.seen_frame_seq = m.frames.sequence();  // stream what comes from now on
  m.note(app::EventSeverity::Info, app::EventCode::NetworkConnection,
         "server listening on " + m.options.bind_address + ":" + std::to_string(port_.load()) +
             (acceptTargets() ? " (targets from network ON)" : " (targets from network off)"));
  m.accept();
  m.schedulePoll();
  running_ = true;
  thread_ = std::thread([this] { impl_->io.run(); });
}

void IgtlServer::stop() {
  if (stopped_) return;
  stopped_ = true;
  if (!running_) return;
  asio::post(impl_->io, [this] { impl_->shutdownAll(); });
  if (thread_.joinable()) thread_.join();
  running_ = false;
  impl_->note(app::EventSeverity::Info, app::EventCode::NetworkConnection, "server stopped");
}

void IgtlServer::setAcceptTargets(bool accept) {
  const bool was = accept_targets_.exchange(accept);
  if (was != accept && impl_) {
    impl_->note(app::EventSeverity::Warning, app::EventCode::NetworkConnection,
                accept ? "targets from network enabled" : "targets from network disabled");
  }
}

IgtlServerCounters IgtlServer::counters() const {
  const auto& c = impl_->counters;
  IgtlServerCounters out;
  out.clients_accepted = c.clients_accepted;
  out.clients_open = c.clients_open;
  out.frames_streamed = c.frames_streamed;
  out.status_messages = c.status_messages;
  out.messages_ignored = c.messages_ignored;
  out.connections_closed_unsound = c.connections_closed_unsound;
  out.targets_submitted = c.targets_submitted;
  out.messages_dropped_slow_client = c.messages_dropped_slow_client;
  return out;
}

}  // namespace cathnav::igtl
