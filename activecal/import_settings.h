// The public API's ImportOptions (activecal/activecal.h: the values of
// `activecal_import --source=folder`'s flags) as the folder importer's
// options (estimation/detection/folder_import.h). The program and the API
// both go through these, so that the same values read the same files the
// same way.
#ifndef ACTIVECAL_ACTIVECAL_IMPORT_SETTINGS_H_
#define ACTIVECAL_ACTIVECAL_IMPORT_SETTINGS_H_

#include <string>

#include "activecal/activecal.h"
#include "estimation/dataset/target_description.h"
#include "estimation/detection/folder_import.h"
#include "geometry/status.h"

namespace activecal {

// The target of `o`: target_file when given, else the target fields.
// `prefix` goes before a field's name in an error ("--" in the program).
StatusOr<TargetDescription> TargetFrom(const api::ImportOptions& o, const std::string& prefix);

// Everything but the target, the name and the output folder (the caller's).
StatusOr<FolderImportOptions> FolderOptionsFrom(const api::ImportOptions& o, const std::string& prefix);

}  // namespace activecal

#endif  // ACTIVECAL_ACTIVECAL_IMPORT_SETTINGS_H_
