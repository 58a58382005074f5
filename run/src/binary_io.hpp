#pragma once
// Little-endian binary records for the run directory's own formats (checkpoints, .sphsnap
// snapshots): fixed-size values, length-prefixed strings (the length's type chosen by the
// format), arrays with or without a count in front, and a reader that checks every length
// against what is left of the file before it allocates.
#include "sph/error.hpp"

#include <bit>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

namespace sph::run::binary {

static_assert(std::endian::native == std::endian::little, "run files are little-endian");

class Writer {
public:
    template <class T> void put(const T& v) {
        b_.append(reinterpret_cast<const char*>(&v), sizeof(T));
    }
    template <class Len = std::uint64_t> void putString(const std::string& s) {
        put(static_cast<Len>(s.size()));
        b_.append(s);
    }
    /// Length (u64 element count) then the elements.
    template <class T> void putArray(const std::vector<T>& a) {
        put(static_cast<std::uint64_t>(a.size()));
        putElements(a);
    }
    /// The elements alone (their count is stored elsewhere in the format).
    template <class T> void putElements(const std::vector<T>& a) {
        b_.append(reinterpret_cast<const char*>(a.data()), a.size() * sizeof(T));
    }
    void reserve(std::size_t n) { b_.reserve(n); }
    void raw(const void* p, std::size_t n) { b_.append(static_cast<const char*>(p), n); }
    const std::string& bytes() const { return b_; }

private:
    std::string b_;
};

class Reader {
public:
    Reader(std::string data, std::string path) : d_(std::move(data)), path_(std::move(path)) {}
    template <class T> T get() {
        T v;
        need(sizeof(T));
        std::memcpy(&v, d_.data() + pos_, sizeof(T));
        pos_ += sizeof(T);
        return v;
    }
    template <class Len = std::uint64_t> std::string getString() {
        const auto n = get<Len>();
        need(n);
        std::string s = d_.substr(pos_, n);
        pos_ += n;
        return s;
    }
    template <class T> std::vector<T> getArray() {
        const auto n = get<std::uint64_t>();
        if (n > (d_.size() - pos_) / sizeof(T))
            throw IoError(path_ + ": damaged file (an array of " + std::to_string(n) +
                          " elements at offset " + std::to_string(pos_) + " runs past its end)");
        std::vector<T> a(n);
        if (n > 0)
            std::memcpy(a.data(), d_.data() + pos_, n * sizeof(T));
        pos_ += n * sizeof(T);
        return a;
    }
    /// `n` elements whose count the format stored elsewhere.
    template <class T> void getElements(std::vector<T>& a, std::size_t n) {
        need(n * sizeof(T));
        a.resize(n);
        if (n > 0)
            std::memcpy(a.data(), d_.data() + pos_, n * sizeof(T));
        pos_ += n * sizeof(T);
    }
    bool atEnd() const { return pos_ == d_.size(); }
    std::size_t pos() const { return pos_; }
    std::size_t remaining() const { return d_.size() - pos_; }

private:
    void need(std::size_t n) const {
        if (d_.size() - pos_ < n)
            throw IoError(path_ + ": truncated file (expected " + std::to_string(n) +
                          " more bytes at offset " + std::to_string(pos_) + ")");
    }
    std::string d_;
    std::string path_;
    std::size_t pos_ = 0;
};

} // namespace sph::run::binary
