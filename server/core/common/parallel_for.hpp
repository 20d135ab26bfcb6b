#pragma once
// Independent work items of one stage spread over threads, for code that must not depend on
// who owns the threads (the collision stage in core/sim runs on the world's thread pool,
// core/world/thread_pool.hpp).  parallel_for(count, body) calls body(i) for every i in
// [0, count), in any order and on any of the runner's threads, and returns when all are done:
// the items must not depend on each other's results, so the outcome is the same on any number
// of threads.  Dispatching allocates nothing: the body is passed by reference, never copied
// into a std::function.
#include <type_traits>

namespace kinedyn {

class ParallelRunner {
 public:
  virtual ~ParallelRunner() = default;

  template <class Body>
  void parallel_for(int count, Body&& body) {
    if (count <= 0) return;
    using B = std::remove_reference_t<Body>;
    run(
        count,
        [](void* ctx, int begin, int end) {
          B& b = *static_cast<B*>(ctx);
          for (int i = begin; i < end; ++i) b(i);
        },
        const_cast<void*>(static_cast<const void*>(&body)));
  }

 protected:
  using RangeFn = void (*)(void*, int, int);
  /// Calls fn(ctx, begin, end) over ranges covering [0, count) exactly once.
  virtual void run(int count, RangeFn fn, void* ctx) = 0;
};

/// body(i) for every i in [0, count): on `runner` when given, else in order on this thread.
template <class Body>
void for_each_index(ParallelRunner* runner, int count, Body&& body) {
  if (runner) {
    runner->parallel_for(count, body);
  } else {
    for (int i = 0; i < count; ++i) body(i);
  }
}

}  // namespace kinedyn
