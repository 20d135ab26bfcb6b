// OpenSession and CloseSession.
#include "core/world/command_checks.hpp"
#include "net/log.hpp"
#include "net/random_hex.hpp"
#include "net/requests.hpp"
#include "net/status.hpp"
#include "net/wire.hpp"

namespace kinedyn::net {

namespace {

// Compares without an early exit, so timing does not reveal how much of a guess was right.
bool same_secret(const std::string& a, const std::string& b) {
  unsigned char diff = a.size() == b.size() ? 0 : 1;
  for (std::size_t i = 0; i < a.size(); ++i)
    diff |= static_cast<unsigned char>(a[i] ^ (i < b.size() ? b[i] : 0));
  return diff == 0;
}

}  // namespace

grpc::Status open_session(ServerState& st, const v1::OpenSessionRequest& req,
                          v1::OpenSessionResponse& resp, const std::string& client) {
  if (grpc::Status s = from_check(world::check_name("client_name", req.client_name())); !s.ok())
    return s;
  const ServerOptions& o = st.options();
  if (!o.auth_secret.empty() && !same_secret(req.secret(), o.auth_secret))
    return unauthenticated(req.secret().empty() ? "secret: this server requires a secret"
                                                : "secret: wrong secret");
  std::string token;
  // Unguessable, and unrelated to the session id and to every other token.
  if (!random_hex128(token)) return internal_error("session token: getrandom failed");
  std::shared_ptr<Session> session;
  {
    std::lock_guard<std::mutex> lock(st.mutex);
    if (static_cast<int>(st.sessions.size()) >= o.max_sessions)
      return resource_exhausted("sessions: " + std::to_string(o.max_sessions) + " open, the limit");
    // Every per-session limit is multiplied by the sessions a client holds: they are capped too.
    int& held = st.sessions_per_client[client];
    if (held >= o.max_sessions_per_client) {
      if (held == 0) st.sessions_per_client.erase(client);
      return resource_exhausted("sessions per client: " + client + " has " + std::to_string(held) +
                                " of " + std::to_string(o.max_sessions_per_client));
    }
    ++held;
    session = std::make_shared<Session>(st.next_session++, std::move(token), req.client_name(),
                                        o.max_requests_per_second, o.max_request_burst);
    session->client = client;
    st.sessions.emplace(session->token, session);
    st.sessions_by_id.emplace(session->id, session.get());
  }
  resp.set_token(session->token);
  resp.set_session_id(session->id);
  resp.set_tick_hz(o.tick_hz);
  resp.set_server_instance(st.instance());
  v1::ServerLimits* l = resp.mutable_limits();
  l->set_max_characters_per_session(o.max_characters_per_session);
  l->set_max_characters_per_world(o.max_characters_per_world);
  l->set_max_requests_per_second(o.max_requests_per_second);
  l->set_max_request_burst(o.max_request_burst);
  l->set_max_message_bytes(o.max_message_bytes);
  l->set_max_clip_bytes(o.max_clip_bytes);
  l->set_max_subscribers_per_world(o.max_subscribers_per_world);
  l->set_max_worlds(o.max_worlds);
  l->set_max_sessions(o.max_sessions);
  log(LogLevel::Info, "session_opened",
      {{"session", session->id}, {"client", session->client_name}, {"peer", client}});
  return grpc::Status::OK;
}

grpc::Status close_session(ServerState& st, const Session& session, const v1::CloseSessionRequest&,
                           v1::CloseSessionResponse& resp) {
  return close_session(
      st, session,
      unauthenticated("session " + std::to_string(session.id) +
                      " closed: CloseSession; its streams end with it; open a new session"),
      resp);
}

grpc::Status close_session(ServerState& st, const Session& session, const grpc::Status& why,
                           v1::CloseSessionResponse& resp) {
  // Its streams end (in every world), its worlds close (which despawns everything in them), its
  // characters elsewhere despawn.
  std::vector<world::WorldId> own_worlds;
  std::vector<world::CharacterId> own_characters;
  std::vector<std::shared_ptr<WorldHub>> hubs;
  {
    std::lock_guard<std::mutex> lock(st.mutex);
    // From here on the token is unknown, and a request of this session already past its
    // authentication (or a command on one of its Play streams) creates nothing: Spawn,
    // CreateWorld and joining a stream check the flag under this lock.
    session.activity->close();
    st.sessions.erase(session.token);
    for (auto& [id, w] : st.worlds) {
      if (w.owner == session.id) own_worlds.push_back(id);
      hubs.push_back(w.hub);
    }
  }
  // Before its worlds close, so that its own streams there say why too.  A stream joining now
  // is either ended here or refused by WorldHub::add (it checks the flag set above under the
  // hub's lock, which end_session takes).  A stream with a write in flight ends once that write
  // completes.
  std::uint32_t streams = 0;
  for (const auto& h : hubs) streams += static_cast<std::uint32_t>(h->end_session(session.id, why));
  hubs.clear();
  std::uint32_t despawned = 0;
  for (world::WorldId id : own_worlds) {
    v1::CloseWorldRequest r;
    r.set_world_id(id);
    v1::CloseWorldResponse out;
    if (close_world(st, session, r, out).ok()) despawned += out.characters_despawned();
  }
  {
    std::lock_guard<std::mutex> lock(st.mutex);
    for (auto& [id, c] : st.characters)
      if (c.owner == session.id) own_characters.push_back(id);
  }
  for (world::CharacterId id : own_characters) {
    v1::DespawnRequest r;
    r.set_character_id(id);
    v1::DespawnResponse out;
    if (despawn(st, session, r, out).ok()) ++despawned;
  }
  {
    std::lock_guard<std::mutex> lock(st.mutex);
    // Once only, however many CloseSession calls race for the same session.
    if (st.sessions_by_id.erase(session.id) != 0) {
      if (auto held = st.sessions_per_client.find(session.client);
          held != st.sessions_per_client.end() && --held->second <= 0)
        st.sessions_per_client.erase(held);
    }
    st.sessions.erase(session.token);
  }
  resp.set_characters_despawned(despawned);
  resp.set_worlds_closed(static_cast<std::uint32_t>(own_worlds.size()));
  resp.set_streams_ended(streams);
  log(LogLevel::Info, "session_closed",
      {{"session", session.id},
       {"characters_despawned", despawned},
       {"worlds_closed", own_worlds.size()},
       {"streams_ended", streams}});
  return grpc::Status::OK;
}

}  // namespace kinedyn::net
