#pragma once
// A JSON value tree with typed access whose errors name the key (bb::UserError), for scene files,
// profiles, fit output and the report's diff.json. Parsing and writing are nlohmann-json's: numbers
// are written as the shortest text that reads back to the same double (integral values as
// integers), NaN and infinities as null; comments are allowed in input files.
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <variant>
#include <vector>

namespace bb::json {

struct Value;
using Array = std::vector<Value>;
// std::map keeps keys sorted, which makes written files stable across runs.
using Object = std::map<std::string, Value>;

struct Value {
    std::variant<std::nullptr_t, bool, double, std::string, Array, Object> v{nullptr};

    Value() = default;
    Value(std::nullptr_t) {}
    Value(bool b) : v(b) {}
    Value(double d) : v(d) {}
    Value(int i) : v(static_cast<double>(i)) {}
    Value(long i) : v(static_cast<double>(i)) {}
    Value(long long i) : v(static_cast<double>(i)) {}
    Value(unsigned long i) : v(static_cast<double>(i)) {}
    Value(unsigned long long i) : v(static_cast<double>(i)) {}
    Value(const char* s) : v(std::string(s)) {}
    Value(std::string s) : v(std::move(s)) {}
    Value(Array a) : v(std::move(a)) {}
    Value(Object o) : v(std::move(o)) {}

    bool is_null() const { return std::holds_alternative<std::nullptr_t>(v); }
    bool is_number() const { return std::holds_alternative<double>(v); }
    bool is_string() const { return std::holds_alternative<std::string>(v); }
    bool is_bool() const { return std::holds_alternative<bool>(v); }
    bool is_array() const { return std::holds_alternative<Array>(v); }
    bool is_object() const { return std::holds_alternative<Object>(v); }

    // Typed access; a wrong type throws bb::UserError naming `what` (the key path for messages).
    double number(const std::string& what = "value") const;
    const std::string& string(const std::string& what = "value") const;
    bool boolean(const std::string& what = "value") const;
    const Array& array(const std::string& what = "value") const;
    const Object& object(const std::string& what = "value") const;
    Object& object_mut();

    bool has(const std::string& key) const;
    // Member of an object; throws bb::UserError "missing key" when absent.
    const Value& at(const std::string& key) const;
    // Member or a default when absent.
    double get(const std::string& key, double fallback) const;
    std::string get(const std::string& key, const std::string& fallback) const;
    bool get_bool(const std::string& key, bool fallback) const;
    Value& operator[](const std::string& key);
};

// Parse text; errors throw bb::UserError with line and column. Arrays and objects nested deeper
// than 256 levels are refused before parsing (20,000 levels overflowed the stack).
Value parse(const std::string& text, const std::string& source_name = "<json>");
Value parse_file(const std::string& path);
// Write; indent < 0 writes compactly. Non-finite numbers are written as null.
std::string dump(const Value& value, int indent = 2);
void write_file(const std::string& path, const Value& value, int indent = 2);

// Throws bb::UserError when `object` has a key not in `allowed` (keys starting with '_' are
// comments), naming `where`, the key, the nearest valid name and the valid keys: a misspelt key
// ("gravty") is an error, not a silent default.
void check_keys(const Value& object, const std::vector<std::string>& allowed,
                const std::string& where);

}  // namespace bb::json
