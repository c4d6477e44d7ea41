#ifndef UAVSEC_CAMPAIGN_REPORT_H_
#define UAVSEC_CAMPAIGN_REPORT_H_

#include "uavsec/campaign/compare.h"
#include "uavsec/h5/hdf5_interface.h"

namespace uavsec {

// Writes the comparison as the group `comparison` of `parent` (replacing one there): one column
// per row field, the audit summary as attributes, and the text table and CSV.
void WriteComparison(const h5::Object& parent, const Comparison& c);

}  // namespace uavsec

#endif  // UAVSEC_CAMPAIGN_REPORT_H_
