#pragma once
// Checks that a component's parser and its key table agree: every key of the resolved case is
// declared in the table, and every Defaulted key of the table (whose default is a plain value)
// is resolved to exactly the table's default when the case does not set it.

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <string>

#include "segmix/config/key_table.hpp"

namespace segmix::test_support {

/// `resolved`: the resolved case as JSON ({section: {key: value}}) of a case that sets none of
/// the table's Defaulted keys.
inline void expect_table_matches_resolved(const config::KeyTable& table,
                                          const nlohmann::json& resolved) {
  using config::KeyType;
  for (const auto& k : table.keys) {
    if (k.presence != config::Presence::Defaulted || !k.default_note.empty()) continue;
    const std::string name(k.name);
    const auto dot = name.find('.');
    const auto section = name.substr(0, dot), key = name.substr(dot + 1);
    const bool present = resolved.contains(section) && resolved[section].contains(key);
    if (!present && !k.when.empty()) continue;  // conditional, e.g. initial.patch_c
    ASSERT_TRUE(present) << name << " is in the table but not in the resolved case";
    const auto& v = resolved[section][key];
    switch (k.type) {
      case KeyType::Real:
        EXPECT_EQ(v.get<double>(), k.real_default) << name;
        break;
      case KeyType::Integer:
        EXPECT_EQ(v.get<long>(), k.int_default) << name;
        break;
      case KeyType::Boolean:
        EXPECT_EQ(v.get<bool>(), k.bool_default) << name;
        break;
      case KeyType::String:
      case KeyType::Path:
      case KeyType::Choice:
        EXPECT_EQ(v.get<std::string>(), std::string(k.text_default)) << name;
        break;
    }
  }
}

/// Every key of the resolved case is declared in one of `tables`.
inline void expect_resolved_keys_declared(const nlohmann::json& resolved,
                                          std::initializer_list<const config::KeyTable*> tables) {
  for (const auto& [section, keys] : resolved.items()) {
    for (const auto& [key, value] : keys.items()) {
      const std::string name = section + "." + key;
      bool declared = false;
      for (const auto* t : tables)
        for (const auto& k : t->keys) declared = declared || k.name == name;
      EXPECT_TRUE(declared) << name << " is read but declared in no key table";
    }
  }
}

}  // namespace segmix::test_support
