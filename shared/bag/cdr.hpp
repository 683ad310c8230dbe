#pragma once
// OMG CDR, little-endian, as ROS 2 (rmw_fastrtps/cyclonedds) puts on the wire and MCAP's `cdr`
// message encoding stores: a 4-byte encapsulation header {0x00, 0x01, 0x00, 0x00}, then fields
// each aligned to its own size, counted from the end of that header. Strings are a uint32 length
// including the NUL, the bytes and the NUL; sequences a uint32 count and the elements.

#include <cstdint>
#include <cstring>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace holo::bag::cdr {

class Writer {
public:
    explicit Writer(std::vector<uint8_t>& out) : out_(out) {
        out_.resize(4);  // encapsulation: CDR_LE, options 0
        out_[0] = 0x00;
        out_[1] = 0x01;
        out_[2] = 0x00;
        out_[3] = 0x00;
    }
    void u8(uint8_t v) { out_.push_back(v); }
    void boolean(bool v) { u8(v ? 1 : 0); }
    void u32(uint32_t v) { prim(v); }
    void i32(int32_t v) { prim(v); }
    void f32(float v) { prim(v); }
    void f64(double v) { prim(v); }
    void str(std::string_view s) {
        u32(static_cast<uint32_t>(s.size() + 1));
        out_.insert(out_.end(), s.begin(), s.end());
        out_.push_back(0);
    }
    /// A uint8[] sequence: count, then the bytes.
    void bytes(std::span<const uint8_t> b) {
        u32(static_cast<uint32_t>(b.size()));
        out_.insert(out_.end(), b.begin(), b.end());
    }
    /// Reserves a uint8[] sequence of n bytes and returns where to write them.
    uint8_t* bytes_uninit(size_t n) {
        u32(static_cast<uint32_t>(n));
        size_t at = out_.size();
        out_.resize(at + n);
        return out_.data() + at;
    }

private:
    void align(size_t n) {
        while ((out_.size() - 4) % n) out_.push_back(0);
    }
    template <typename T>
    void prim(T v) {
        align(sizeof(T));
        uint8_t b[sizeof(T)];
        std::memcpy(b, &v, sizeof(T));  // the host is little-endian (x86-64, aarch64)
        out_.insert(out_.end(), b, b + sizeof(T));
    }
    std::vector<uint8_t>& out_;
};

/// Bounds-checked reader; after a read past the end ok() is false and values are zero.
class Reader {
public:
    explicit Reader(std::span<const uint8_t> b) : b_(b) {
        if (b_.size() < 4 || b_[0] != 0x00 || b_[1] != 0x01) ok_ = false;
        at_ = 4;
    }
    uint8_t u8() { return get<uint8_t>(); }
    bool boolean() { return u8() != 0; }
    uint32_t u32() { return get<uint32_t>(); }
    int32_t i32() { return get<int32_t>(); }
    float f32() { return get<float>(); }
    double f64() { return get<double>(); }
    std::string str() {
        uint32_t n = u32();
        if (!ok_ || n == 0) return {};  // some writers store "" as length 0
        if (b_.size() - at_ < n) {
            ok_ = false;
            return {};
        }
        std::string s(reinterpret_cast<const char*>(b_.data() + at_), n - 1);
        at_ += n;
        return s;
    }
    std::span<const uint8_t> bytes() {
        uint32_t n = u32();
        if (!ok_ || b_.size() - at_ < n) {
            ok_ = false;
            return {};
        }
        auto s = b_.subspan(at_, n);
        at_ += n;
        return s;
    }
    bool ok() const { return ok_; }

private:
    template <typename T>
    T get() {
        while (ok_ && (at_ - 4) % sizeof(T)) ++at_;
        if (!ok_ || at_ > b_.size() || b_.size() - at_ < sizeof(T)) {
            ok_ = false;
            return T{};
        }
        T v;
        std::memcpy(&v, b_.data() + at_, sizeof(T));
        at_ += sizeof(T);
        return v;
    }
    std::span<const uint8_t> b_;
    size_t at_ = 0;
    bool ok_ = true;
};

}  // namespace holo::bag::cdr
