#pragma once
// Every message type in msgs/, in one list. The launcher's type table (launch::message_type, the
// types a launch file may name) and `holo topic echo`'s printer (shared/cli/common/
// message_fields.cpp) walk it; a new message type is added here.

#include <string_view>

#include "msgs/camera.hpp"
#include "msgs/foreground.hpp"
#include "msgs/point_cloud.hpp"
#include "msgs/render.hpp"
#include "msgs/test_pattern.hpp"

namespace holo::msgs {

template <typename... M>
struct TypeList {};

using AllMessages = TypeList<Blob, RgbdFrame, MaskFrame, ForegroundFrame, FlowFrame, PointCloud, HdrViews,
                             DisplayFrame, EyePosition, NodeTiming>;

/// Calls `fn.template operator()<M>()` for every type M of AllMessages, in the list's order
/// (`fn` is a lambda such as `[&]<typename M>() { ... }`).
template <typename Fn>
void for_each_message_type(Fn&& fn) {
    [&]<typename... M>(TypeList<M...>) { (fn.template operator()<M>(), ...); }(AllMessages{});
}

/// Calls `fn.template operator()<M>()` for the type M of AllMessages whose kTypeName is `name`;
/// false, without a call, when no type has that name.
template <typename Fn>
bool visit_message_type(std::string_view name, Fn&& fn) {
    bool found = false;
    for_each_message_type([&]<typename M>() {
        if (!found && M::kTypeName == name) {
            found = true;
            fn.template operator()<M>();
        }
    });
    return found;
}

}  // namespace holo::msgs
