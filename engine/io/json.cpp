#include "io/json.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "io/atomic_write.hpp"
#include "io/error.hpp"

namespace bb::json {

namespace {
[[noreturn]] void type_error(const std::string& what, const char* expected) {
    throw UserError(what + ": expected " + expected);
}

using Lib = nlohmann::json;

Value from_lib(const Lib& j) {
    switch (j.type()) {
        case Lib::value_t::null:
        case Lib::value_t::discarded:
            return Value();
        case Lib::value_t::boolean:
            return Value(j.get<bool>());
        case Lib::value_t::number_integer:
        case Lib::value_t::number_unsigned:
        case Lib::value_t::number_float:
            return Value(j.get<double>());
        case Lib::value_t::string:
            return Value(j.get<std::string>());
        case Lib::value_t::array: {
            Array a;
            a.reserve(j.size());
            for (const auto& e : j) a.push_back(from_lib(e));
            return Value(std::move(a));
        }
        case Lib::value_t::object: {
            Object o;
            for (const auto& [k, e] : j.items()) o.emplace(k, from_lib(e));
            return Value(std::move(o));
        }
        case Lib::value_t::binary:
            break;
    }
    throw UserError("unsupported JSON value (binary)");
}

// Integral doubles below 2^53 are written as integers ("3", not "3.0"); every other number as
// the shortest text that reads back to the same double; NaN and infinities as null.
Lib to_lib(const Value& v) {
    if (v.is_null()) return nullptr;
    if (v.is_bool()) return std::get<bool>(v.v);
    if (v.is_number()) {
        const double d = std::get<double>(v.v);
        if (!std::isfinite(d)) return nullptr;
        if (d == std::trunc(d) && std::fabs(d) < 9007199254740992.0)
            return static_cast<std::int64_t>(d);
        return d;
    }
    if (v.is_string()) return std::get<std::string>(v.v);
    if (v.is_array()) {
        Lib a = Lib::array();
        for (const auto& e : std::get<Array>(v.v)) a.push_back(to_lib(e));
        return a;
    }
    Lib o = Lib::object();
    for (const auto& [k, e] : std::get<Object>(v.v)) o[k] = to_lib(e);
    return o;
}

// Levenshtein distance, for "did you mean" on misspelt keys.
size_t edit_distance(const std::string& a, const std::string& b) {
    std::vector<size_t> row(b.size() + 1);
    for (size_t j = 0; j <= b.size(); ++j) row[j] = j;
    for (size_t i = 1; i <= a.size(); ++i) {
        size_t diag = row[0];
        row[0] = i;
        for (size_t j = 1; j <= b.size(); ++j) {
            const size_t up = row[j];
            row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0 : 1)});
            diag = up;
        }
    }
    return row[b.size()];
}
}  // namespace

double Value::number(const std::string& what) const {
    if (!is_number()) type_error(what, "a number");
    return std::get<double>(v);
}
const std::string& Value::string(const std::string& what) const {
    if (!is_string()) type_error(what, "a string");
    return std::get<std::string>(v);
}
bool Value::boolean(const std::string& what) const {
    if (!is_bool()) type_error(what, "true or false");
    return std::get<bool>(v);
}
const Array& Value::array(const std::string& what) const {
    if (!is_array()) type_error(what, "an array");
    return std::get<Array>(v);
}
const Object& Value::object(const std::string& what) const {
    if (!is_object()) type_error(what, "an object");
    return std::get<Object>(v);
}
Object& Value::object_mut() {
    if (is_null()) v = Object{};
    if (!is_object()) type_error("value", "an object");
    return std::get<Object>(v);
}
bool Value::has(const std::string& key) const {
    return is_object() && std::get<Object>(v).count(key) > 0;
}
const Value& Value::at(const std::string& key) const {
    const auto& o = object("value");
    auto it = o.find(key);
    if (it == o.end()) throw UserError("missing key '" + key + "'");
    return it->second;
}
double Value::get(const std::string& key, double fallback) const {
    return has(key) ? at(key).number(key) : fallback;
}
std::string Value::get(const std::string& key, const std::string& fallback) const {
    return has(key) ? at(key).string(key) : fallback;
}
bool Value::get_bool(const std::string& key, bool fallback) const {
    return has(key) ? at(key).boolean(key) : fallback;
}
Value& Value::operator[](const std::string& key) { return object_mut()[key]; }

namespace {

// Arrays and objects inside each other deeper than this are refused before they are parsed: the
// conversion to a Value (and a Value's destructor) recurse once per level, and 20,000 levels
// overflowed the stack (rc 139). Every file of this project nests fewer than ten.
constexpr int kMaxDepth = 256;

// Throws bb::UserError at the line and column of the first bracket past kMaxDepth. Strings and
// comments are skipped; whatever else is wrong with the text is left to the parser.
void check_depth(const std::string& text, const std::string& source_name) {
    int depth = 0;
    size_t line = 1, col = 1;
    for (size_t i = 0; i < text.size(); ++i, ++col) {
        const char c = text[i];
        if (c == '\n') {
            ++line;
            col = 0;
        } else if (c == '"') {
            for (++i, ++col; i < text.size() && text[i] != '"'; ++i, ++col) {
                if (text[i] == '\\') ++i, ++col;
                if (i < text.size() && text[i] == '\n') ++line, col = 0;
            }
        } else if (c == '/' && i + 1 < text.size() && text[i + 1] == '/') {
            while (i + 1 < text.size() && text[i + 1] != '\n') ++i;
        } else if (c == '/' && i + 1 < text.size() && text[i + 1] == '*') {
            for (i += 2, col += 2; i < text.size() && text.compare(i, 2, "*/") != 0; ++i, ++col)
                if (text[i] == '\n') ++line, col = 0;
            ++i, ++col;
        } else if (c == '[' || c == '{') {
            if (++depth > kMaxDepth)
                throw UserError(source_name + ":" + std::to_string(line) + ":" +
                                std::to_string(col) + ": arrays and objects nested deeper than " +
                                std::to_string(kMaxDepth) + " levels");
        } else if (c == ']' || c == '}') {
            --depth;
        }
    }
}

// "<line>:<col>" of the first occurrence of `token`, for a message the library gives without a
// position; "" when not found.
std::string position_of(const std::string& text, const std::string& token) {
    const size_t at = text.find(token);
    if (at == std::string::npos) return "";
    size_t line = 1, col = 1;
    for (size_t i = 0; i < at; ++i) {
        if (text[i] == '\n') {
            ++line;
            col = 1;
        } else {
            ++col;
        }
    }
    return std::to_string(line) + ":" + std::to_string(col);
}

// The first number of `text` (outside strings) that does not fit a double, e.g. 1e400.
std::string overflowing_number(const std::string& text) {
    bool in_string = false;
    for (size_t i = 0; i < text.size(); ++i) {
        const char c = text[i];
        if (in_string) {
            if (c == '\\')
                ++i;
            else if (c == '"')
                in_string = false;
            continue;
        }
        if (c == '"') {
            in_string = true;
        } else if (c == '-' || (c >= '0' && c <= '9')) {
            size_t j = i + 1;
            while (j < text.size() && std::strchr("0123456789eE+-.", text[j])) ++j;
            const std::string token = text.substr(i, j - i);
            if (!std::isfinite(std::strtod(token.c_str(), nullptr))) return token;
            i = j - 1;
        }
    }
    return "";
}

// A key given twice in one object: the library keeps the last silently.
struct DuplicateKey {
    std::string key;
};

}  // namespace

Value parse(const std::string& text, const std::string& source_name) {
    check_depth(text, source_name);
    // Keys seen in each open object, innermost last.
    std::vector<std::vector<std::string>> keys;
    const Lib::parser_callback_t unique_keys = [&keys](int, Lib::parse_event_t event, Lib& parsed) {
        if (event == Lib::parse_event_t::object_start) keys.emplace_back();
        if (event == Lib::parse_event_t::object_end && !keys.empty()) keys.pop_back();
        if (event == Lib::parse_event_t::key && !keys.empty()) {
            const std::string k = parsed.get<std::string>();
            auto& seen = keys.back();
            if (std::find(seen.begin(), seen.end(), k) != seen.end()) throw DuplicateKey{k};
            seen.push_back(k);
        }
        return true;
    };
    try {
        // Comments (// and /* */) are allowed in human-written scene and profile files.
        return from_lib(Lib::parse(text, unique_keys, true, true));
    } catch (const DuplicateKey& d) {
        throw UserError(source_name + ": the key '" + d.key +
                        "' is given twice in one object (the last would silently win)");
    } catch (const Lib::out_of_range& e) {
        // Only numbers are range-checked while parsing ("number overflow", 1e400).
        const std::string token = overflowing_number(text);
        const std::string where = token.empty() ? "" : position_of(text, token);
        throw UserError(source_name + (where.empty() ? "" : ":" + where) + ": the number " +
                        (token.empty() ? std::string() : "'" + token + "' ") +
                        "is out of range (larger than a double holds)");
    } catch (const Lib::parse_error& e) {
        // Name the line and column of the offending byte, then the library's reason.
        size_t line = 1, col = 1;
        const size_t upto = std::min<size_t>(e.byte > 0 ? e.byte - 1 : 0, text.size());
        for (size_t i = 0; i < upto; ++i) {
            if (text[i] == '\n') {
                ++line;
                col = 1;
            } else {
                ++col;
            }
        }
        std::string why = e.what();
        if (const auto p = why.find(": "); p != std::string::npos) why = why.substr(p + 2);
        throw UserError(source_name + ":" + std::to_string(line) + ":" + std::to_string(col) +
                        ": " + why);
    }
}

Value parse_file(const std::string& path) {
    std::ifstream in(path);
    if (!in) throw UserError("cannot open '" + path + "'");
    std::stringstream ss;
    ss << in.rdbuf();
    return parse(ss.str(), path);
}

std::string dump(const Value& value, int indent) {
    std::string out = to_lib(value).dump(indent < 0 ? -1 : indent);
    if (indent >= 0) out += '\n';
    return out;
}

void check_keys(const Value& object, const std::vector<std::string>& allowed,
                const std::string& where) {
    for (const auto& [key, value] : object.object(where)) {
        if (!key.empty() && key[0] == '_') continue;  // "_comment" and the like
        if (std::find(allowed.begin(), allowed.end(), key) != allowed.end()) continue;
        std::string best;
        size_t best_d = std::string::npos;
        for (const auto& a : allowed)
            if (const size_t d = edit_distance(key, a); d < best_d) {
                best_d = d;
                best = a;
            }
        std::string msg = where + ": unknown key '" + key + "'";
        if (!best.empty() && best_d <= std::max<size_t>(2, key.size() / 3))
            msg += " (did you mean '" + best + "'?)";
        msg += "; valid keys:";
        for (const auto& a : allowed) msg += " " + a;
        throw UserError(msg);
    }
}

void write_file(const std::string& path, const Value& value, int indent) {
    io::write_file_atomically(path, dump(value, indent));
}

}  // namespace bb::json
