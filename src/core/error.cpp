#include "core/error.hpp"

namespace conifer {

namespace {
std::string joinWhere(const std::string& where, const std::string& reason) {
    return where.empty() ? reason : where + ": " + reason;
}
} // namespace

InputError::InputError(std::string where, std::string reason)
    : std::runtime_error(joinWhere(where, reason)), where_(std::move(where)),
      reason_(std::move(reason)) {}

} // namespace conifer
