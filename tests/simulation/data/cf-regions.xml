<?xml version="1.0"?>
<standardized_region_list>
  <version_number>posmoor-subset</version_number>
  <date>2026-12-21</date>
  <entry id="global"></entry>
</standardized_region_list>
