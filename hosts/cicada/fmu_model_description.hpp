// modelDescription.xml of an exported FMU (FMI 2.0, co-simulation only), from its shape.
#pragma once

#include <string>

#include "fmu_export_shape.hpp"

namespace cicada::host {

// s.manifest.guid must be set; model_identifier names the binary (binaries/linux64/<id>.so).
std::string ModelDescriptionXml(const FmuExportShape& s, const std::string& model_identifier,
                                const std::string& generation_tool);

}  // namespace cicada::host
