<?xml version="1.0" encoding="UTF-8"?>
<!DOCTYPE properties SYSTEM "cpf.dtd">
<!--
  The control demo: a first-order Plant, a PI Controller closing the loop over two port
  connections, and a Reporter writing the step response to demo-report.csv.

    deployer run configs/demo.xml     (from the repository root; Ctrl-C stops it, or give
                                       the duration option, see docs/running.md)

  Property files are found next to this file; the report file is written to the current
  directory (ReportFile in demo-reporting.cpf is a relative path).
-->
<properties>

  <!-- The plant: 100 Hz.  ORO_SCHED_OTHER so that the demo runs without real-time limits; see
       docs/running.md for ORO_SCHED_RT and the limits it needs. -->
  <struct name="Plant" type="Plant">
    <struct name="Activity" type="PeriodicActivity">
      <simple name="Period" type="double"><value>0.01</value></simple>
      <simple name="Priority" type="short"><value>0</value></simple>
      <simple name="Scheduler" type="string"><value>ORO_SCHED_OTHER</value></simple>
    </struct>
    <!-- strict: plant.cpf must give every property of the Plant -->
    <simple name="PropertyFile" type="string"><value>plant.cpf</value></simple>
    <simple name="AutoConf" type="boolean"><value>1</value></simple>
    <simple name="AutoStart" type="boolean"><value>1</value></simple>
    <struct name="Ports" type="PropertyBag">
      <simple name="Position" type="string"><value>PositionConnection</value></simple>
      <simple name="Command" type="string"><value>CommandConnection</value></simple>
    </struct>
  </struct>

  <!-- The controller: same rate as the plant. -->
  <struct name="Controller" type="Controller">
    <struct name="Activity" type="PeriodicActivity">
      <simple name="Period" type="double"><value>0.01</value></simple>
      <simple name="Priority" type="short"><value>0</value></simple>
      <simple name="Scheduler" type="string"><value>ORO_SCHED_OTHER</value></simple>
    </struct>
    <!-- only the listed properties change; the others keep their defaults -->
    <simple name="UpdateProperties" type="string"><value>controller.cpf</value></simple>
    <simple name="AutoConf" type="boolean"><value>1</value></simple>
    <simple name="AutoStart" type="boolean"><value>1</value></simple>
    <struct name="Ports" type="PropertyBag">
      <simple name="Position" type="string"><value>PositionConnection</value></simple>
      <simple name="Command" type="string"><value>CommandConnection</value></simple>
    </struct>
  </struct>

  <!-- The reporter: 20 rows a second of what demo-reporting.cpf lists. -->
  <struct name="Reporter" type="OCL::FileReporting">
    <struct name="Activity" type="PeriodicActivity">
      <simple name="Period" type="double"><value>0.05</value></simple>
      <simple name="Priority" type="short"><value>0</value></simple>
      <simple name="Scheduler" type="string"><value>ORO_SCHED_OTHER</value></simple>
    </struct>
    <!-- as OCL's examples do: load (and create) the reporting properties -->
    <simple name="LoadProperties" type="string"><value>demo-reporting.cpf</value></simple>
    <simple name="AutoConf" type="boolean"><value>1</value></simple>
    <simple name="AutoStart" type="boolean"><value>1</value></simple>
    <!-- the reporter reads the components it reports on, so they must be its peers -->
    <struct name="Peers" type="PropertyBag">
      <simple type="string"><value>Plant</value></simple>
      <simple type="string"><value>Controller</value></simple>
    </struct>
  </struct>

  <!-- Connection policies (RTT 2.x style): keep the latest sample, lock-free. -->
  <struct name="PositionConnection" type="ConnPolicy">
    <simple name="type" type="short"><value>0</value></simple>
    <simple name="lock_policy" type="short"><value>2</value></simple>
  </struct>
  <struct name="CommandConnection" type="ConnPolicy">
    <simple name="type" type="short"><value>0</value></simple>
    <simple name="lock_policy" type="short"><value>2</value></simple>
  </struct>

</properties>
