<?xml version="1.0"?>
<area_type_table>
  <version_number>posmoor-subset</version_number>
  <date>2026-12-21</date>
  <entry id="sea"><description>posmoor uses no area types.</description></entry>
</area_type_table>
