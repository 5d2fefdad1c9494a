//! swellcast-csv
