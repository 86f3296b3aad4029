#pragma once
// A non-owning reference to a callable, called through one indirect call and never allocating.
// The loop calls its tick callback through this instead of std::function so that a tick costs no
// allocation and no type erasure beyond one function pointer. The referenced callable must outlive
// the FunctionRef (in the loop it lives on the caller's stack for the duration of run()).

#include <functional>
#include <memory>
#include <type_traits>
#include <utility>

namespace hilemu::realtime {

template <typename Signature>
class FunctionRef;

template <typename Result, typename... Arguments>
class FunctionRef<Result(Arguments...)> {
 public:
  template <typename Callable>
  requires(!std::is_same_v<std::remove_cvref_t<Callable>, FunctionRef> &&
           std::is_invocable_r_v<Result, Callable&, Arguments...>) FunctionRef(Callable&& callable)
  noexcept  // NOLINT(google-explicit-constructor): reference semantics
      : object_(const_cast<void*>(static_cast<const void*>(std::addressof(callable)))),
        call_([](void* object, Arguments... arguments) -> Result {
          return std::invoke(*static_cast<std::remove_reference_t<Callable>*>(object),
                             std::forward<Arguments>(arguments)...);
        }) {}

  Result operator()(Arguments... arguments) const { return call_(object_, std::forward<Arguments>(arguments)...); }

 private:
  void* object_;
  Result (*call_)(void*, Arguments...);
};

}  // namespace hilemu::realtime
