// ListActions, UploadClip, RequestAction.  The catalog lists what DATA and uploads hold
// (core/world/action_catalog); RequestAction resolves the action for the character's model
// (core/world/action_libraries) and predicts the synthesizer's answer (core/world/character_synth).
#include <stdlib.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>

#include "core/common/error.hpp"
#include "core/motion/clip_import.hpp"
#include "core/motion/clip_io.hpp"
#include "core/synth/transition.hpp"
#include "core/world/command_checks.hpp"
#include "net/log.hpp"
#include "net/requests.hpp"
#include "net/status.hpp"
#include "net/wire.hpp"

namespace kinedyn::net {

namespace {

// A private directory for one upload, removed when this goes out of scope.
struct UploadDir {
  std::string path;
  UploadDir() {
    std::string pattern =
        (std::filesystem::temp_directory_path() / "kinedyn-upload-XXXXXX").string();
    if (mkdtemp(pattern.data())) path = pattern;
  }
  ~UploadDir() {
    std::error_code ec;
    if (!path.empty()) std::filesystem::remove_all(path, ec);
  }
};

// The importer names the file it read; the client knows it as NAME.bvh.
std::string strip_prefix(std::string message, const std::string& prefix) {
  for (auto at = message.find(prefix); at != std::string::npos; at = message.find(prefix))
    message.erase(at, prefix.size());
  return message;
}

}  // namespace

grpc::Status list_actions(ServerState& st, const Session&, const v1::ListActionsRequest&,
                          v1::ListActionsResponse& resp) {
  for (const auto& a : st.actions.list()) {
    v1::ActionInfo* out = resp.add_actions();
    out->set_name(a.name);
    out->set_source(a.source);
  }
  return grpc::Status::OK;
}

grpc::Status import_upload(const v1::UploadClipRequest& req, std::shared_ptr<const Clip>& clip) {
  const v1::ClipOptions& o = req.options();
  // The importer reads files: the bytes go to a private file named as the client calls it.
  UploadDir dir;
  if (dir.path.empty()) return internal_error("UploadClip: cannot create a temporary directory");
  const std::string file = dir.path + "/" + req.name() + ".bvh";
  ImportOptions options;
  options.map = o.map();
  options.scale = o.scale();
  options.skip_frames = static_cast<int>(o.skip_frames());
  if (o.has_t_init()) options.t_init = o.t_init();
  if (o.has_t_term()) options.t_term = o.t_term();
  ImportResult imported;
  try {
    write_file_atomically(file, req.bvh());
    imported = import_clip(file, options);
  } catch (const Error& e) {
    return invalid_argument("bvh: " + strip_prefix(e.what(), dir.path + "/"));
  }
  imported.clip.name = req.name();
  imported.clip.source = "upload:" + req.name() + ".bvh";
  clip = std::make_shared<const Clip>(std::move(imported.clip));
  return grpc::Status::OK;
}

grpc::Status upload_clip(ServerState& st, const Session& session, const v1::UploadClipRequest& req,
                         v1::UploadClipResponse& resp) {
  if (grpc::Status s = from_check(world::check_name("name", req.name())); !s.ok()) return s;
  const std::size_t limit = st.options().max_clip_bytes;
  if (req.bvh().size() > limit)
    return resource_exhausted("bvh: " + std::to_string(req.bvh().size()) +
                              " bytes is above the clip limit of " + std::to_string(limit) +
                              " bytes");
  if (req.bvh().empty()) return invalid_argument("bvh: empty");
  const v1::ClipOptions& o = req.options();
  if (!std::isfinite(o.scale()) || o.scale() < 0.0)
    return invalid_argument("options.scale: must be finite and >= 0 (0: detect)");
  if (!o.map().empty())
    if (grpc::Status s = from_check(world::check_name("options.map", o.map())); !s.ok()) return s;
  for (auto [field, has, value] : {std::tuple{"options.t_init", o.has_t_init(), o.t_init()},
                                   std::tuple{"options.t_term", o.has_t_term(), o.t_term()}})
    if (has && (!std::isfinite(value) || value < 0.0))
      return invalid_argument(std::string(field) + ": must be finite and >= 0");
  if (o.skip_frames() > 1000000) return invalid_argument("options.skip_frames: too large");
  world::ActionInfo existing;
  if (st.actions.find(req.name(), existing))
    return {grpc::StatusCode::ALREADY_EXISTS,
            "name: an action '" + req.name() + "' exists (" + existing.source + ")"};

  std::shared_ptr<const Clip> clip;
  if (grpc::Status s = import_upload(req, clip); !s.ok()) return s;
  {
    // Under the state's lock when recording, so the log orders the upload among the commands
    // (a spawn or request after it in the log saw it).
    std::unique_lock<std::mutex> lock(st.mutex, std::defer_lock);
    if (st.recorder) lock.lock();
    if (!st.actions.add_upload(req.name(), clip))
      return {grpc::StatusCode::ALREADY_EXISTS, "name: an action '" + req.name() + "' exists"};
    st.action_libraries.add_upload(clip);  // playable by every model it fits
    if (st.recorder) st.recorder->upload(req);
  }
  resp.mutable_action()->set_name(req.name());
  resp.mutable_action()->set_source("upload");
  resp.set_frames(clip->frame_count);
  resp.set_t_total(clip->t_total);
  resp.set_t_init(clip->t_init);
  resp.set_t_term(clip->t_term);
  resp.set_import_report(clip->import_report);
  log(LogLevel::Info, "clip_uploaded",
      {{"session", session.id},
       {"name", req.name()},
       {"frames", clip->frame_count},
       {"t_total", clip->t_total},
       {"bytes", req.bvh().size()}});
  return grpc::Status::OK;
}

grpc::Status request_action(ServerState& st, const Session& session,
                            const v1::RequestActionRequest& req, v1::RequestActionResponse& resp) {
  if (grpc::Status s = from_check(world::check_name("action", req.action())); !s.ok()) return s;
  if (grpc::Status s = check_enum("transition", req.transition(), v1::Transition_IsValid,
                                  "TRANSITION_BLEND or TRANSITION_CONNECT");
      !s.ok())
    return s;
  if (grpc::Status s = check_enum("timing", req.timing(), v1::Timing_IsValid,
                                  "TIMING_AFTER_CURRENT or TIMING_IMMEDIATE");
      !s.ok())
    return s;
  world::ActionRequest request;
  request.action = req.action();
  request.transition = req.transition() == v1::TRANSITION_CONNECT ? world::Transition::Connect
                                                                  : world::Transition::Blend;
  request.timing =
      req.timing() == v1::TIMING_IMMEDIATE ? world::Timing::Immediate : world::Timing::AfterCurrent;

  std::lock_guard<std::mutex> lock(st.mutex);
  CharacterEntry* c = nullptr;
  WorldEntry* w = nullptr;
  if (grpc::Status s = find_own_character_locked(st, session, req.character_id(), c, w); !s.ok())
    return s;
  // The action for this character's model (3.3): a name nobody knows is NOT_FOUND; an action
  // made for another skeleton is a rejection with its reason.
  std::string problem;
  std::shared_ptr<const synth::Action> action;
  try {
    action = st.action_libraries.resolve(c->model, req.action(), problem);
  } catch (const Error& e) {
    problem = e.what();
  }
  if (!action && problem.empty()) {
    world::ActionInfo listed;
    if (!st.actions.find(req.action(), listed))
      return not_found("action: no action '" + req.action() + "' (ListActions lists them)");
    problem = "action " + req.action() + " is listed but cannot be loaded";
  }
  if (!action) {
    resp.set_accepted(false);
    resp.set_reason(std::string(synth::reason_code(synth::RejectReason::SkeletonMismatch)) + ": " +
                    problem);
    return grpc::Status::OK;
  }
  // Judged now from what the tick last published (3.4.1–3.4.3); the tick decides again when it
  // applies the request and reports a late rejection as an ACTION_REJECTED event.
  const synth::Transition transition = request.transition == world::Transition::Connect
                                           ? synth::Transition::Connect
                                           : synth::Transition::Blend;
  const synth::Timing timing = request.timing == world::Timing::Immediate
                                   ? synth::Timing::Immediate
                                   : synth::Timing::AfterCurrent;
  const world::Tick next = w->world->next_tick();
  world::ActionPrediction p;
  if (c->synth) {
    p = world::predict_action_request(c->synth->read(), *c->model, *action, transition, timing,
                                      next, w->world->settings().dt());
  } else {
    p.reason = "invalid_request: the character has no synthesizer";
  }
  resp.set_accepted(p.accepted);
  if (!p.accepted) {
    resp.set_reason(p.reason);
    return grpc::Status::OK;  // a rejection is a normal reply (animation.proto)
  }
  request.resolved = action;
  world::Tick tick = 0;
  if (grpc::Status s = submit_locked(
          *w, world::ActionRequestCommand{req.character_id(), std::move(request)}, tick);
      !s.ok())
    return s;
  if (st.recorder) st.recorder->action(w->world->id(), tick, req);
  // The next request's prediction sees this one before the tick applies it (under st.mutex,
  // so the order is the submission order).
  c->synth->record_accepted(std::move(action), transition, timing);
  resp.set_start_tick(std::max(p.start_tick, tick));
  return grpc::Status::OK;
}

}  // namespace kinedyn::net
