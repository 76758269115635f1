/* The FMI 2.0 types that an exporting FMU needs beyond those the importer calls
 * (cicada/fmi/fmi2_functions.h): FMU states, serialisation bytes and the status kinds of
 * fmi2Get*Status, written from the FMI 2.0.x standard (sections 2.1.2, 2.1.8 and 4.2.3). */
#ifndef CICADA_FMI_EXPORT_FMI2_EXPORT_TYPES_H
#define CICADA_FMI_EXPORT_FMI2_EXPORT_TYPES_H

#include "cicada/fmi/fmi2_functions.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef void* fmi2FMUstate;
typedef char fmi2Byte;
typedef enum { fmi2DoStepStatus, fmi2PendingStatus, fmi2LastSuccessfulTime, fmi2Terminated } fmi2StatusKind;

#define fmi2TypesPlatform "default"
#define fmi2Version "2.0"

#ifdef __cplusplus
}
#endif
#endif
