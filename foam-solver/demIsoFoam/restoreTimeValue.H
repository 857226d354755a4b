// A restart continues from the time value the interrupted run held, not from
// the one its directory name spells: OpenFOAM's Time takes the start time
// from the name ("0.005", 6 digits), which is one unit in the last place off
// the sum of time steps the run reached (0.00500000000000000097), and that
// difference would show in every later time value (particle output, time-
// dependent boundary conditions). <time>/uniform/time keeps the value with
// all its digits; it is used when it names the same time.
{
    IOdictionary timeDict
    (
        IOobject
        (
            "time",
            runTime.timeName(),
            "uniform",
            runTime,
            IOobject::READ_IF_PRESENT,
            IOobject::NO_WRITE,
            false
        )
    );

    scalar storedValue = 0;
    if
    (
        timeDict.readIfPresent("value", storedValue)
     && storedValue != runTime.value()
     && runTime.timeName(storedValue) == runTime.timeName()
    )
    {
        char digits[32];
        std::snprintf(digits, sizeof(digits), "%.17g", storedValue);
        Info<< "Time value " << runTime.timeName() << " continued as "
            << digits << " (uniform/time)" << nl << endl;
        runTime.setTime(storedValue, runTime.timeIndex());
    }
}
