"""Design verification of a position mooring against DNV-OS-E301 (ISO 19901-7 / API RP 2SK as
alternatives): ULS, ALS, thruster assistance, anchor loads, offsets, FLS (issue 15)."""
