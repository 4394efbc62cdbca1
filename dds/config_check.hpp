// Checks a user-given Cyclone DDS configuration file before it reaches Cyclone (which
// would echo a foreign file, e.g. --dds-config /etc/passwd, into its error output).
#pragma once

#include <string>

namespace cefc::dds {

/// Checks that `xml` (the text of the file `path`) is a Cyclone DDS configuration: its
/// first element (after an XML declaration and comments) is <CycloneDDS ...>. Throws
/// std::invalid_argument naming `what` and the path, never echoing the text.
void check_config_xml(const std::string& xml, const std::string& what, const std::string& path);

}  // namespace cefc::dds
