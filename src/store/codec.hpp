#pragma once
// Encodings of the study store, private to it: samples as little-endian IEEE-754 float64 blobs,
// and numbers in JSON text (metrics, gains) so that every double reads back bit for bit.

#include <cstddef>
#include <map>
#include <string>
#include <vector>

namespace armrehab::store::detail {

// Sample blob: 8 bytes per sample, least significant byte first, whatever the host's byte order.
std::vector<unsigned char> encode_float64_le(const std::vector<double>& samples);
// Turns n samples read as raw blob bytes into the host's doubles, in place (nothing to do on a
// little-endian host).
void float64_le_to_native(double* samples, std::size_t n);

// JSON numbers: a finite double is written in the shortest form that reads back to the same
// double; JSON has no NaN or infinity, so those are the strings "NaN", "Infinity", "-Infinity".
std::string metrics_to_json(const std::map<std::string, double>& metrics);
std::map<std::string, double> metrics_from_json(const std::string& text);
std::string array_to_json(const std::vector<double>& values);
std::vector<double> array_from_json(const std::string& text);

// Throws std::invalid_argument naming what unless text is a JSON object (empty text reads as {}).
void check_json_object(const std::string& text, const std::string& what);
// The two texts hold the same JSON value (whitespace and key order aside).
bool json_equal(const std::string& a, const std::string& b);

}  // namespace armrehab::store::detail
