// The one way a C entry point runs library code: exceptions stop here and become a status
// code, a thread-local message and, for calls on a handle, the handle's message.
#pragma once

#include <cstddef>
#include <exception>
#include <new>
#include <string>

#include "core/error.hpp"

namespace otf::capi {

inline int fail(const HandleError* handle_error, const char* function, int status,
                const char* message) noexcept {
    record_thread_error(function, message);
    if (handle_error != nullptr) handle_error->set(function, message);
    return status;
}

// Runs body(); returns OTF_OK or the status of whatever it threw.
template <class Body>
int guard(const char* function, const HandleError* handle_error, Body&& body) noexcept {
    try {
        body();
        return OTF_OK;
    } catch (const Error& e) {
        return fail(handle_error, function, e.status(), e.what());
    } catch (const std::bad_alloc&) {
        return fail(handle_error, function, OTF_E_NO_MEMORY, "out of memory");
    } catch (const std::exception& e) {
        return fail(handle_error, function, OTF_E_INTERNAL, e.what());
    } catch (...) {
        return fail(handle_error, function, OTF_E_INTERNAL, "unknown exception");
    }
}

// The per-handle error store of a handle (any struct with an `error` member), or none.
template <class Handle>
const HandleError* error_of(const Handle* handle) {
    return handle != nullptr ? &handle->error : nullptr;
}

// A required pointer argument.
template <class T>
T* require(const char* name, T* pointer) {
    if (pointer == nullptr) throw Error(OTF_E_NULL, std::string(name) + " is NULL");
    return pointer;
}

// A flat call's output array: at least `needed` values, named by its count constant.
inline void require_capacity(std::size_t capacity, std::size_t needed, const char* count_name) {
    if (capacity < needed)
        throw Error(OTF_E_CAPACITY, "out_capacity is " + std::to_string(capacity) + "; it must be at least " +
                                        count_name + " (" + std::to_string(needed) + ")");
}

}  // namespace otf::capi
