<?xml version="1.0" encoding="UTF-8"?>
<testsuites name="occupant check" tests="7" failures="2" errors="1">
  <testsuite name="good" tests="3" failures="0" errors="0">
    <testcase classname="occupant.good" name="theta3_rad"/>
    <testcase classname="occupant.good" name="omega3_rad_per_s"/>
    <testcase classname="occupant.good" name="contact"/>
  </testsuite>
  <testsuite name="bad &lt;&amp;&gt;" tests="3" failures="2" errors="0">
    <testcase classname="occupant.bad &lt;&amp;&gt;" name="theta3_rad">
      <failure message="theta3_rad: max |difference| 1.600e-2 rad &gt; tolerance 5.0e-4, worst at t = 0.0612 s: reference 0.5, candidate 0.516" type="tolerance">theta3_rad: max |difference| 1.600e-2 rad &gt; tolerance 5.0e-4, worst at t = 0.0612 s: reference 0.5, candidate 0.516
theta3_rad: ISO/TS 18571 rating 0.8000 (fair) &lt; minimum 0.94 (corridor 1.0000, phase 1.0000, magnitude 0.5000, slope 0.5000)</failure>
    </testcase>
    <testcase classname="occupant.bad &lt;&amp;&gt;" name="energy_j"/>
    <testcase classname="occupant.bad &lt;&amp;&gt;" name="contact">
      <failure message="contact time: |difference| 1.203e-4 s &gt; tolerance 1.0e-5 s (reference 0.0611797 s, candidate 0.0613 s)" type="tolerance">contact time: |difference| 1.203e-4 s &gt; tolerance 1.0e-5 s (reference 0.0611797 s, candidate 0.0613 s)
closing speed: relative difference 9.223e-3 &gt; tolerance 2.0e-3 (reference 15.3415 m/s, candidate 15.2 m/s)</failure>
    </testcase>
  </testsuite>
  <testsuite name="diverging" tests="1" failures="0" errors="1">
    <testcase classname="occupant.diverging" name="run">
      <error message="analytic solver: the state is non-finite at t = 0.003 s &lt;&amp;&gt;" type="error">analytic solver: the state is non-finite at t = 0.003 s &lt;&amp;&gt;
source: scenarios/diverging.toml</error>
    </testcase>
  </testsuite>
</testsuites>
