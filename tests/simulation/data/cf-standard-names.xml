<?xml version="1.0"?>
<standard_name_table>
  <version_number>posmoor-subset</version_number>
  <last_modified>2026-12-21T00:00:00Z</last_modified>
  <entry id="platform_roll"><canonical_units>degree</canonical_units><description>(CF standard-name table)</description></entry>
  <entry id="platform_pitch"><canonical_units>degree</canonical_units><description>(CF standard-name table)</description></entry>
  <entry id="platform_yaw"><canonical_units>degree</canonical_units><description>(CF standard-name table)</description></entry>
</standard_name_table>
