#ifndef UAVSEC_CAMPAIGN_RESULTS_H_
#define UAVSEC_CAMPAIGN_RESULTS_H_

// A campaign's results: job records (io/job_file.h), the merge of job files (merge.h), the
// statistical comparison (compare.h, statistics in sample/statistics.h) and its presentation as
// text, CSV and HDF5 (report.h).
#include "uavsec/campaign/compare.h"  // IWYU pragma: export
#include "uavsec/campaign/merge.h"    // IWYU pragma: export
#include "uavsec/campaign/report.h"   // IWYU pragma: export
#include "uavsec/io/job_file.h"       // IWYU pragma: export

#endif  // UAVSEC_CAMPAIGN_RESULTS_H_
