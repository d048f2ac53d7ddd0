"""Quanser error codes, the emulator's message texts, and the exception classes.

The numbers are Quanser's (``QERR_*`` of the HIL SDK, positive; the API raises them
negated). The message texts are the emulator's own, written for this project.

As in Quanser's wrapper, ``HILError(code)`` stores ``code`` unchanged: the HIL functions
return negative codes and the wrapper raises ``HILError(result)``, so ``error_code`` is
negative and re-raising ``HILError(e.error_code)`` keeps the sign.
"""
from __future__ import annotations

__all__ = ["ErrorCode", "GenericError", "HILError", "message_for"]


class ErrorCode:
    """Quanser error numbers (positive; the API raises them negated: ``-ErrorCode.X``)."""

    INVALID_ARGUMENT = 4
    INVALID_BUFFER_SIZE = 29
    WOULD_BLOCK = 34
    INVALID_STATE = 63
    OPERATION_IN_PROGRESS = 87
    INVALID_CARD_HANDLE = 88
    CARD_TYPE_ARGUMENT_IS_NULL = 93
    FUNCTION_NOT_SUPPORTED = 94
    MISSING_ANALOG_INPUTS = 95
    MISSING_ANALOG_OUTPUTS = 96
    MISSING_ENCODER_INPUTS = 97
    MISSING_PWM_OUTPUTS = 98
    MISSING_DIGITAL_INPUTS = 99
    MISSING_DIGITAL_OUTPUTS = 100
    MISSING_OTHER_INPUTS = 101
    MISSING_OTHER_OUTPUTS = 102
    MISSING_CLOCK_INPUTS = 103
    TASK_ARGUMENT_IS_NULL = 104
    INVALID_TASK_HANDLE = 105
    UNABLE_TO_OPEN_DRIVER = 107
    BOARD_NOT_FOUND = 108
    BOARD_IN_USE = 109
    BUFFER_OVERFLOW = 111
    ANALOG_INPUT_CHANNELS_NOT_SUPPORTED = 119
    TOO_MANY_ANALOG_INPUT_CHANNELS = 120
    INVALID_ANALOG_INPUT_CHANNEL = 121
    ENCODER_INPUT_CHANNELS_NOT_SUPPORTED = 122
    TOO_MANY_ENCODER_INPUT_CHANNELS = 123
    INVALID_ENCODER_INPUT_CHANNEL = 124
    DIGITAL_INPUT_CHANNELS_NOT_SUPPORTED = 125
    TOO_MANY_DIGITAL_INPUT_CHANNELS = 126
    INVALID_DIGITAL_INPUT_CHANNEL = 127
    OTHER_INPUT_CHANNELS_NOT_SUPPORTED = 128
    TOO_MANY_OTHER_INPUT_CHANNELS = 129
    INVALID_OTHER_INPUT_CHANNEL = 130
    ANALOG_OUTPUT_CHANNELS_NOT_SUPPORTED = 131
    TOO_MANY_ANALOG_OUTPUT_CHANNELS = 132
    INVALID_ANALOG_OUTPUT_CHANNEL = 133
    PWM_OUTPUT_CHANNELS_NOT_SUPPORTED = 134
    TOO_MANY_PWM_OUTPUT_CHANNELS = 135
    INVALID_PWM_OUTPUT_CHANNEL = 136
    DIGITAL_OUTPUT_CHANNELS_NOT_SUPPORTED = 137
    TOO_MANY_DIGITAL_OUTPUT_CHANNELS = 138
    INVALID_DIGITAL_OUTPUT_CHANNEL = 139
    OTHER_OUTPUT_CHANNELS_NOT_SUPPORTED = 140
    TOO_MANY_OTHER_OUTPUT_CHANNELS = 141
    INVALID_OTHER_OUTPUT_CHANNEL = 142
    CONFLICTING_DIGITAL_DIRECTIONS = 143
    CLOCK_NOT_SUPPORTED = 144
    HARDWARE_CLOCK_IN_USE = 145
    TOO_MANY_CLOCKS = 146
    CLOCK_MODE_NOT_SUPPORTED = 147
    PWM_MODE_NOT_SUPPORTED = 148
    CLOCK_FREQUENCY_NOT_POSITIVE = 149
    CLOCK_FREQUENCY_TOO_HIGH = 150
    CLOCK_FREQUENCY_TOO_LOW = 151
    DUTY_CYCLE_NOT_POSITIVE = 153
    DUTY_CYCLE_TOO_HIGH = 154
    TOO_MANY_SAMPLES_FOR_BUFFER = 159
    MISSING_ANALOG_INPUT_BUFFER = 160
    MISSING_ENCODER_INPUT_BUFFER = 161
    MISSING_DIGITAL_INPUT_BUFFER = 162
    MISSING_OTHER_INPUT_BUFFER = 163
    MISSING_ANALOG_OUTPUT_BUFFER = 164
    MISSING_PWM_OUTPUT_BUFFER = 165
    MISSING_DIGITAL_OUTPUT_BUFFER = 166
    MISSING_OTHER_OUTPUT_BUFFER = 167
    READING_FROM_WRITE_ONLY_TASK = 168
    WRITING_TO_READ_ONLY_TASK = 169
    ERROR_MESSAGE_NOT_FOUND = 172
    UNRECOGNIZED_BOARD_TYPE = 179
    MISSING_CLOCK_MODES = 315
    MISSING_ENCODER_COUNTS = 316
    MISSING_PWM_MODES = 317
    MISSING_PWM_FREQUENCIES = 318
    MISSING_PWM_DUTY_CYCLES = 319
    INVALID_NUMBER_OF_SAMPLES_IN_BUFFER = 320
    INVALID_NUMBER_OF_SAMPLES = 321
    MISSING_ANALOG_MINIMUMS = 385
    MISSING_ANALOG_MAXIMUMS = 386
    INVALID_ANALOG_INPUT_RANGE = 397
    INVALID_ANALOG_OUTPUT_RANGE = 398
    CARD_IDENTIFIER_ARGUMENT_IS_NULL = 399
    BUFFER_IS_NULL = 429
    ENCODER_QUADRATURE_MODE_NOT_SUPPORTED = 434
    MISSING_ENCODER_QUADRATURE_MODES = 435
    INVALID_ENCODER_QUADRATURE_MODE = 436
    MISSING_ENCODER_FILTER_FREQUENCIES = 437
    INVALID_ENCODER_FILTER_FREQUENCY = 438
    HIL_READ_ANALOG_CODES_NOT_SUPPORTED = 442
    HIL_WRITE_ANALOG_CODES_NOT_SUPPORTED = 507
    CARD_SPECIFIC_OPTION_NOT_RECOGNIZED = 573
    CARD_SPECIFIC_OPTION_VALUE_NOT_RECOGNIZED = 574
    HIL_INVALID_DIGITAL_STATE = 600
    CLOCK_PERIOD_TOO_HIGH = 606
    CLOCK_PERIOD_TOO_LOW = 607
    MISSING_PROPERTIES = 673
    MISSING_PROPERTIES_BUFFER = 674
    PROPERTY_NOT_RECOGNIZED = 681
    MISSING_DIGITAL_CONFIGURATIONS = 718
    MISSING_PWM_CONFIGURATIONS = 719
    MISSING_PWM_ALIGNMENTS = 720
    MISSING_PWM_POLARITIES = 721
    MISSING_PWM_DEADBANDS = 722
    INVALID_PWM_CONFIGURATION = 723
    INVALID_PWM_ALIGNMENT = 724
    INVALID_PWM_POLARITY = 725
    INVALID_PWM_DEADBAND = 727
    HIL_AT_LEAST_ONE_CHANNEL_REQUIRED = 978
    INVALID_BUFFER_MODE = 1080
    BOARD_ALREADY_OPEN = 1073
    STALL_OCCURRED = 1037


# The emulator's own texts (not Quanser's).
_TEXT = {
    ErrorCode.INVALID_ARGUMENT: "an argument has an invalid value",
    ErrorCode.INVALID_BUFFER_SIZE: "a buffer is too small, or its elements are not of the C type the function reads",
    ErrorCode.WOULD_BLOCK: "the operation would block",
    ErrorCode.INVALID_STATE: "the object is not in a state that allows this operation",
    ErrorCode.OPERATION_IN_PROGRESS: "the operation is already in progress",
    ErrorCode.INVALID_CARD_HANDLE: "the card is not open (closed, never opened, or closed by close_all)",
    ErrorCode.CARD_TYPE_ARGUMENT_IS_NULL: "no card type was given",
    ErrorCode.FUNCTION_NOT_SUPPORTED: "this card does not support the function",
    ErrorCode.MISSING_ANALOG_INPUTS: "analog input channels are None but their number is not zero",
    ErrorCode.MISSING_ANALOG_OUTPUTS: "analog output channels are None but their number is not zero",
    ErrorCode.MISSING_ENCODER_INPUTS: "encoder channels are None but their number is not zero",
    ErrorCode.MISSING_PWM_OUTPUTS: "PWM channels are None but their number is not zero",
    ErrorCode.MISSING_DIGITAL_INPUTS: "digital input channels are None but their number is not zero",
    ErrorCode.MISSING_DIGITAL_OUTPUTS: "digital output channels are None but their number is not zero",
    ErrorCode.MISSING_OTHER_INPUTS: "other input channels are None but their number is not zero",
    ErrorCode.MISSING_OTHER_OUTPUTS: "other output channels are None but their number is not zero",
    ErrorCode.MISSING_CLOCK_INPUTS: "clocks are None but their number is not zero",
    ErrorCode.TASK_ARGUMENT_IS_NULL: "the task is None",
    ErrorCode.INVALID_TASK_HANDLE: "the task does not exist (deleted, or created on another card)",
    ErrorCode.UNABLE_TO_OPEN_DRIVER: "the card's driver could not be opened (the emulated rig could not be built)",
    ErrorCode.BOARD_NOT_FOUND: "no emulated board has that identifier (each emulated type has board \"0\")",
    ErrorCode.BOARD_IN_USE: "the board is already open in another HIL object of this process",
    ErrorCode.BUFFER_OVERFLOW: "the task buffer overflowed (samples not read, or not written, in time)",
    ErrorCode.ANALOG_INPUT_CHANNELS_NOT_SUPPORTED: "this card has no analog inputs",
    ErrorCode.TOO_MANY_ANALOG_INPUT_CHANNELS: "more analog input channels than the card has",
    ErrorCode.INVALID_ANALOG_INPUT_CHANNEL: "an analog input channel number the card does not have",
    ErrorCode.ENCODER_INPUT_CHANNELS_NOT_SUPPORTED: "this card has no encoder inputs",
    ErrorCode.TOO_MANY_ENCODER_INPUT_CHANNELS: "more encoder channels than the card has",
    ErrorCode.INVALID_ENCODER_INPUT_CHANNEL: "an encoder channel number the card does not have",
    ErrorCode.DIGITAL_INPUT_CHANNELS_NOT_SUPPORTED: "this card has no digital inputs",
    ErrorCode.TOO_MANY_DIGITAL_INPUT_CHANNELS: "more digital input channels than the card has",
    ErrorCode.INVALID_DIGITAL_INPUT_CHANNEL: "a digital input channel number the card does not have",
    ErrorCode.OTHER_INPUT_CHANNELS_NOT_SUPPORTED: "this card has no other inputs",
    ErrorCode.TOO_MANY_OTHER_INPUT_CHANNELS: "more other input channels than the card has",
    ErrorCode.INVALID_OTHER_INPUT_CHANNEL: "an other-input channel number the card does not have",
    ErrorCode.ANALOG_OUTPUT_CHANNELS_NOT_SUPPORTED: "this card has no analog outputs",
    ErrorCode.TOO_MANY_ANALOG_OUTPUT_CHANNELS: "more analog output channels than the card has",
    ErrorCode.INVALID_ANALOG_OUTPUT_CHANNEL: "an analog output channel number the card does not have",
    ErrorCode.PWM_OUTPUT_CHANNELS_NOT_SUPPORTED: "this card has no PWM outputs",
    ErrorCode.TOO_MANY_PWM_OUTPUT_CHANNELS: "more PWM channels than the card has",
    ErrorCode.INVALID_PWM_OUTPUT_CHANNEL: "a PWM channel number the card does not have",
    ErrorCode.DIGITAL_OUTPUT_CHANNELS_NOT_SUPPORTED: "this card has no digital outputs",
    ErrorCode.TOO_MANY_DIGITAL_OUTPUT_CHANNELS: "more digital output channels than the card has",
    ErrorCode.INVALID_DIGITAL_OUTPUT_CHANNEL: "a digital output channel number the card does not have",
    ErrorCode.OTHER_OUTPUT_CHANNELS_NOT_SUPPORTED: "this card has no other outputs",
    ErrorCode.TOO_MANY_OTHER_OUTPUT_CHANNELS: "more other output channels than the card has",
    ErrorCode.INVALID_OTHER_OUTPUT_CHANNEL: "an other-output channel number the card does not have",
    ErrorCode.CONFLICTING_DIGITAL_DIRECTIONS: "a digital channel was asked to be both an input and an output",
    ErrorCode.CLOCK_NOT_SUPPORTED: "the card does not have that clock",
    ErrorCode.HARDWARE_CLOCK_IN_USE: "that hardware clock already times another running task",
    ErrorCode.TOO_MANY_CLOCKS: "more clocks than the card has",
    ErrorCode.CLOCK_MODE_NOT_SUPPORTED: "the clock does not support that mode",
    ErrorCode.PWM_MODE_NOT_SUPPORTED: "the PWM output does not support that mode",
    ErrorCode.CLOCK_FREQUENCY_NOT_POSITIVE: "the clock frequency must be positive",
    ErrorCode.CLOCK_FREQUENCY_TOO_HIGH: "the clock frequency is above what this clock (or the emulation) allows",
    ErrorCode.CLOCK_FREQUENCY_TOO_LOW: "the clock frequency is below what this clock allows",
    ErrorCode.DUTY_CYCLE_NOT_POSITIVE: "a PWM duty cycle is negative",
    ErrorCode.DUTY_CYCLE_TOO_HIGH: "a PWM duty cycle is above 1",
    ErrorCode.TOO_MANY_SAMPLES_FOR_BUFFER: "more samples asked for at once than the task buffer holds",
    ErrorCode.MISSING_ANALOG_INPUT_BUFFER: "the analog input buffer is None but analog channels were given",
    ErrorCode.MISSING_ENCODER_INPUT_BUFFER: "the encoder buffer is None but encoder channels were given",
    ErrorCode.MISSING_DIGITAL_INPUT_BUFFER: "the digital input buffer is None but digital channels were given",
    ErrorCode.MISSING_OTHER_INPUT_BUFFER: "the other-input buffer is None but other channels were given",
    ErrorCode.MISSING_ANALOG_OUTPUT_BUFFER: "the analog output buffer is None but analog channels were given",
    ErrorCode.MISSING_PWM_OUTPUT_BUFFER: "the PWM buffer is None but PWM channels were given",
    ErrorCode.MISSING_DIGITAL_OUTPUT_BUFFER: "the digital output buffer is None but digital channels were given",
    ErrorCode.MISSING_OTHER_OUTPUT_BUFFER: "the other-output buffer is None but other channels were given",
    ErrorCode.READING_FROM_WRITE_ONLY_TASK: "the task writes outputs; it cannot be read",
    ErrorCode.WRITING_TO_READ_ONLY_TASK: "the task reads inputs; it cannot be written",
    ErrorCode.ERROR_MESSAGE_NOT_FOUND: "no message text exists for that error code",
    ErrorCode.UNRECOGNIZED_BOARD_TYPE: "unrecognised board type",
    ErrorCode.MISSING_CLOCK_MODES: "the clock modes buffer is None",
    ErrorCode.MISSING_ENCODER_COUNTS: "the encoder counts buffer is None",
    ErrorCode.MISSING_PWM_MODES: "the PWM modes buffer is None",
    ErrorCode.MISSING_PWM_FREQUENCIES: "the PWM frequencies buffer is None",
    ErrorCode.MISSING_PWM_DUTY_CYCLES: "the PWM duty cycles buffer is None",
    ErrorCode.INVALID_NUMBER_OF_SAMPLES_IN_BUFFER: "the task buffer must hold at least one sample",
    ErrorCode.INVALID_NUMBER_OF_SAMPLES: "the number of samples must be positive (or HIL.INFINITE)",
    ErrorCode.MISSING_ANALOG_MINIMUMS: "the range minima buffer is None",
    ErrorCode.MISSING_ANALOG_MAXIMUMS: "the range maxima buffer is None",
    ErrorCode.INVALID_ANALOG_INPUT_RANGE: "the card's analog inputs do not support that range",
    ErrorCode.INVALID_ANALOG_OUTPUT_RANGE: "the card's analog outputs do not support that range",
    ErrorCode.CARD_IDENTIFIER_ARGUMENT_IS_NULL: "no card identifier was given",
    ErrorCode.BUFFER_IS_NULL: "a buffer is None",
    ErrorCode.ENCODER_QUADRATURE_MODE_NOT_SUPPORTED: "the card's encoders do not support that quadrature mode",
    ErrorCode.MISSING_ENCODER_QUADRATURE_MODES: "the quadrature modes buffer is None",
    ErrorCode.INVALID_ENCODER_QUADRATURE_MODE: "a quadrature mode must be 0 (none), 1, 2 or 4",
    ErrorCode.MISSING_ENCODER_FILTER_FREQUENCIES: "the filter frequencies buffer is None",
    ErrorCode.INVALID_ENCODER_FILTER_FREQUENCY: "an encoder filter frequency must be positive and finite",
    ErrorCode.HIL_READ_ANALOG_CODES_NOT_SUPPORTED: "this card does not read raw analog codes",
    ErrorCode.HIL_WRITE_ANALOG_CODES_NOT_SUPPORTED: "this card does not write raw analog codes",
    ErrorCode.CARD_SPECIFIC_OPTION_NOT_RECOGNIZED: "a card-specific option the card does not know",
    ErrorCode.CARD_SPECIFIC_OPTION_VALUE_NOT_RECOGNIZED: "a card-specific option value the card does not know",
    ErrorCode.HIL_INVALID_DIGITAL_STATE: "a digital state must be LOW 0, HIGH 1, TRISTATE 2 or NO_CHANGE 3",
    ErrorCode.CLOCK_PERIOD_TOO_HIGH: "the watchdog timeout is longer than the card allows",
    ErrorCode.CLOCK_PERIOD_TOO_LOW: "the watchdog timeout is shorter than the card allows",
    ErrorCode.MISSING_PROPERTIES: "the properties buffer is None",
    ErrorCode.MISSING_PROPERTIES_BUFFER: "the property values buffer is None",
    ErrorCode.PROPERTY_NOT_RECOGNIZED: "a property the card does not know",
    ErrorCode.MISSING_DIGITAL_CONFIGURATIONS: "the digital configurations buffer is None",
    ErrorCode.MISSING_PWM_CONFIGURATIONS: "the PWM configurations buffer is None",
    ErrorCode.MISSING_PWM_ALIGNMENTS: "the PWM alignments buffer is None",
    ErrorCode.MISSING_PWM_POLARITIES: "the PWM polarities buffer is None",
    ErrorCode.MISSING_PWM_DEADBANDS: "the PWM deadband buffer is None",
    ErrorCode.INVALID_PWM_CONFIGURATION: "an invalid PWM configuration",
    ErrorCode.INVALID_PWM_ALIGNMENT: "an invalid PWM alignment",
    ErrorCode.INVALID_PWM_POLARITY: "an invalid PWM polarity",
    ErrorCode.INVALID_PWM_DEADBAND: "a PWM deadband must be non-negative",
    ErrorCode.HIL_AT_LEAST_ONE_CHANNEL_REQUIRED: "a task needs at least one channel",
    ErrorCode.INVALID_BUFFER_MODE: "the buffer overflow mode must be one of BufferOverflowMode",
    ErrorCode.BOARD_ALREADY_OPEN: "the board is already open in another process",
    ErrorCode.STALL_OCCURRED: "the emulated plant stalled",
}

_NAMES = {v: k for k, v in vars(ErrorCode).items() if not k.startswith("_")}


def message_for(error_code: int) -> str | None:
    """The emulator's text for a (negative or positive) Quanser code, None if it has none."""
    code = abs(int(error_code))
    text = _TEXT.get(code)
    if text is None:
        return None
    return f"{text} (Quanser error {code}, {_NAMES[code]})"


class GenericError(Exception):
    """A Quanser error: ``error_code`` is stored as given (the API passes it negative)."""

    def __init__(self, error_code, detail: str | None = None):
        super().__init__(error_code)
        self.error_code = error_code
        self.detail = detail  # emulator extra: what exactly was wrong
        if detail and hasattr(self, "add_note"):
            # str(e) stays the number (as Quanser's); an uncaught error's traceback shows the text too.
            try:
                self.add_note(self.get_error_message())
            except GenericError:
                self.add_note(detail)

    def __str__(self):
        return str(self.error_code)

    def get_error_message(self, locale=None, buffer_size=-1) -> str:
        """The message text for ``error_code``; ``locale`` is accepted and ignored.

        A code with no text raises :class:`GenericError` with -ERROR_MESSAGE_NOT_FOUND,
        the way Quanser's wrapper raises when the message lookup fails (assumed).
        """
        try:
            text = message_for(self.error_code)
        except (TypeError, ValueError):
            text = None
        if text is None:
            raise GenericError(-ErrorCode.ERROR_MESSAGE_NOT_FOUND,
                               f"no message text for error code {self.error_code!r}")
        if self.detail:
            text = f"{text}: {self.detail}"
        if isinstance(buffer_size, int) and buffer_size > 0:
            text = text[: max(buffer_size - 1, 0)]
        return text


class HILError(GenericError):
    """An error of the (emulated) card; ``error_code`` is negative, ``str(e)`` is the number."""
