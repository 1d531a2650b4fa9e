"""placeholder replaced below"""
class InsertRateRegion:
    pass
